// A config as `-c FILE --set ...` gives it (the reader: readers.h, read_config).
#include "tests/fuzz/fuzz_input.h"

SKELMO_FUZZ_TARGET(read_config)
