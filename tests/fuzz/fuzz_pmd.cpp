// A 0 A.D. PMD mesh (the reader: readers.h, read_pmd).
#include "tests/fuzz/fuzz_input.h"

SKELMO_FUZZ_TARGET(read_pmd)
