// A 0 A.D. DDS texture (the reader: readers.h, read_dds).
#include "tests/fuzz/fuzz_input.h"

SKELMO_FUZZ_TARGET(read_dds)
