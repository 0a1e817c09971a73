// BVH text (the reader: readers.h, read_bvh).
#include "tests/fuzz/fuzz_input.h"

SKELMO_FUZZ_TARGET(read_bvh)
