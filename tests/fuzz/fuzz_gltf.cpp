// A glTF asset (the reader: readers.h, read_gltf).
#include "tests/fuzz/fuzz_input.h"

SKELMO_FUZZ_TARGET(read_gltf)
