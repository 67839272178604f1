// Exclusive prefix sum of a uint array of any length, in blocks (Blelloch
// 1990): scan_blocks scans each block of BLOCK_LEN values and writes the
// block's total to block_sums; the host scans block_sums the same way
// (recursively, until one block remains) and add_block_offsets adds each
// block's scanned offset to its values. Sums wrap modulo 2^32.
//
// Needs work_group_scan.cl before it. The host defines LOCAL_SIZE (the
// work-group size, a power of two) and SCAN_ITEMS (values per work-item).

#define BLOCK_LEN (LOCAL_SIZE * SCAN_ITEMS)

// One work-group per block. `input` and `output` may be the same buffer.
__kernel __attribute__((reqd_work_group_size(LOCAL_SIZE, 1, 1)))
void scan_blocks(__global const uint* input, __global uint* output, const uint len, __global uint* block_sums)
{
    __local uint block[BLOCK_LEN];
    __local uint sums[LOCAL_SIZE];
    const uint lid = get_local_id(0);
    const uint first = get_group_id(0) * BLOCK_LEN;

    for (uint i = lid; i < BLOCK_LEN; i += LOCAL_SIZE) {
        const uint index = first + i;
        block[i] = index < len ? input[index] : 0;
    }
    const uint total = tile_scan_exclusive(block, SCAN_ITEMS, sums);
    for (uint i = lid; i < BLOCK_LEN; i += LOCAL_SIZE) {
        const uint index = first + i;
        if (index < len) {
            output[index] = block[i];
        }
    }
    if (lid == 0) {
        block_sums[get_group_id(0)] = total;
    }
}

// One work-group per block: adds the block's entry of the scanned block sums
// to each of its values.
__kernel __attribute__((reqd_work_group_size(LOCAL_SIZE, 1, 1)))
void add_block_offsets(__global uint* output, const uint len, __global const uint* block_offsets)
{
    const uint offset = block_offsets[get_group_id(0)];
    const uint first = get_group_id(0) * BLOCK_LEN;
    for (uint i = get_local_id(0); i < BLOCK_LEN; i += LOCAL_SIZE) {
        const uint index = first + i;
        if (index < len) {
            output[index] += offset;
        }
    }
}
