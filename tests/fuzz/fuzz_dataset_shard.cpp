// A dataset shard (the reader: readers.h, read_dataset_shard).
#include "tests/fuzz/fuzz_input.h"

SKELMO_FUZZ_TARGET(read_dataset_shard)
