// A 0 A.D. PSA animation (the reader: readers.h, read_psa).
#include "tests/fuzz/fuzz_input.h"

SKELMO_FUZZ_TARGET(read_psa)
