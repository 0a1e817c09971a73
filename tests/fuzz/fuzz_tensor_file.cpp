// A safetensors-layout file (the reader: readers.h, read_tensor_file).
#include "tests/fuzz/fuzz_input.h"

SKELMO_FUZZ_TARGET(read_tensor_file)
