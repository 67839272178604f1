// One pass of a stable LSD radix sort of (key, value) uint pairs on the
// RADIX_BITS-bit digit at `shift`, after Satish, Harris & Garland (2009),
// "Designing efficient sorting algorithms for manycore GPUs":
//
//   count_digits    each work-group counts the digits of its tile of
//                   TILE_LEN pairs into histogram[digit * num_tiles + tile];
//   (host)          an exclusive scan of the histogram turns it into the
//                   first output position of every (digit, tile) run;
//   scatter_digits  each work-group ranks its tile stably in local memory,
//                   reorders it by digit there, and writes each digit's run
//                   to consecutive output positions.
//
// Needs work_group_scan.cl before it. The host defines LOCAL_SIZE (the
// work-group size, a power of two) and SORT_ITEMS (pairs per work-item).

#define RADIX_BITS 4
#define RADIX_BUCKETS (1 << RADIX_BITS)
#define TILE_LEN (LOCAL_SIZE * SORT_ITEMS)
#define DIGIT(key, shift) (((key) >> (shift)) & (RADIX_BUCKETS - 1))

// digit_counts is digit-major: digit_counts[digit * LOCAL_SIZE + lid] counts
// work-item lid's keys with that digit, so each work-item writes only its
// own column and no atomics are needed.
void clear_digit_counts(__local uint* digit_counts)
{
    const uint lid = get_local_id(0);
    for (uint digit = 0; digit < RADIX_BUCKETS; ++digit) {
        digit_counts[digit * LOCAL_SIZE + lid] = 0;
    }
}

// Takes work-item lid's run of SORT_ITEMS pairs of the tile (its first
// `count` pairs), in tile order, and counts their digits at `shift`.
void take_run(__local const uint* tile_keys, __local const uint* tile_values, const uint count, const uint shift,
              uint* key, uint* value, __local uint* digit_counts)
{
    const uint lid = get_local_id(0);
    const uint own = lid * SORT_ITEMS;
    for (uint i = 0; i < SORT_ITEMS; ++i) {
        if (own + i < count) {
            key[i] = tile_keys[own + i];
            value[i] = tile_values[own + i];
            digit_counts[DIGIT(key[i], shift) * LOCAL_SIZE + lid] += 1;
        }
    }
}

// Puts the run back into the tile at its ranks: digit_counts scanned holds
// the rank of work-item lid's first key of each digit (stable: in run order).
void place_run(__local uint* tile_keys, __local uint* tile_values, const uint count, const uint shift,
               const uint* key, const uint* value, __local uint* digit_counts)
{
    const uint lid = get_local_id(0);
    const uint own = lid * SORT_ITEMS;
    for (uint i = 0; i < SORT_ITEMS; ++i) {
        if (own + i < count) {
            const uint rank = digit_counts[DIGIT(key[i], shift) * LOCAL_SIZE + lid]++;
            tile_keys[rank] = key[i];
            tile_values[rank] = value[i];
        }
    }
}

__kernel __attribute__((reqd_work_group_size(LOCAL_SIZE, 1, 1)))
void count_digits(__global const uint* keys_in, const uint len, const uint shift, __global uint* histogram)
{
    __local uint digit_counts[RADIX_BUCKETS * LOCAL_SIZE];
    __local uint sums[LOCAL_SIZE];
    const uint lid = get_local_id(0);
    const uint tile = get_group_id(0);
    const uint num_tiles = get_num_groups(0);
    const uint first = tile * TILE_LEN;

    // Counting ignores order, so work-items read with a stride (coalesced).
    clear_digit_counts(digit_counts);
    for (uint i = lid; i < TILE_LEN; i += LOCAL_SIZE) {
        const uint index = first + i;
        if (index < len) {
            digit_counts[DIGIT(keys_in[index], shift) * LOCAL_SIZE + lid] += 1;
        }
    }
    // After the scan, the count of a digit is the difference of the starts
    // of it and the next digit.
    const uint total = tile_scan_exclusive(digit_counts, RADIX_BUCKETS, sums);
    for (uint digit = lid; digit < RADIX_BUCKETS; digit += LOCAL_SIZE) {
        const uint end = digit + 1 < RADIX_BUCKETS ? digit_counts[(digit + 1) * LOCAL_SIZE] : total;
        histogram[digit * num_tiles + tile] = end - digit_counts[digit * LOCAL_SIZE];
    }
}

// `offsets` is the exclusively scanned histogram of count_digits for the same
// keys_in, len and shift. The *_in and *_out buffers must be distinct.
__kernel __attribute__((reqd_work_group_size(LOCAL_SIZE, 1, 1)))
void scatter_digits(__global const uint* keys_in, __global const uint* values_in, const uint len, const uint shift,
                    __global const uint* offsets, __global uint* keys_out, __global uint* values_out)
{
    __local uint tile_keys[TILE_LEN];
    __local uint tile_values[TILE_LEN];
    __local uint digit_counts[RADIX_BUCKETS * LOCAL_SIZE];
    __local uint sums[LOCAL_SIZE];
    __local uint digit_base[RADIX_BUCKETS];
    const uint lid = get_local_id(0);
    const uint tile = get_group_id(0);
    const uint num_tiles = get_num_groups(0);
    const uint first = tile * TILE_LEN;
    const uint count = min(len - first, (uint)TILE_LEN);

    // Load the tile (coalesced), then take this work-item's contiguous run
    // of SORT_ITEMS pairs, in input order, and count its digits.
    for (uint i = lid; i < count; i += LOCAL_SIZE) {
        tile_keys[i] = keys_in[first + i];
        tile_values[i] = values_in[first + i];
    }
    clear_digit_counts(digit_counts);
    barrier(CLK_LOCAL_MEM_FENCE);
    uint key[SORT_ITEMS];
    uint value[SORT_ITEMS];
    take_run(tile_keys, tile_values, count, shift, key, value, digit_counts);

    // Scanned digit-major, digit_counts[digit * LOCAL_SIZE + lid] is the
    // number of the tile's keys with a smaller digit plus those with this
    // digit in earlier work-items: the local rank of this work-item's first
    // key with that digit. Each digit's run in the output starts at its
    // offset; digit_base maps a local rank to the output position.
    tile_scan_exclusive(digit_counts, RADIX_BUCKETS, sums);
    for (uint digit = lid; digit < RADIX_BUCKETS; digit += LOCAL_SIZE) {
        digit_base[digit] = offsets[digit * num_tiles + tile] - digit_counts[digit * LOCAL_SIZE];
    }
    barrier(CLK_LOCAL_MEM_FENCE);

    // Rank in input order (stable) and reorder the tile by digit.
    place_run(tile_keys, tile_values, count, shift, key, value, digit_counts);
    barrier(CLK_LOCAL_MEM_FENCE);

    // Consecutive work-items write consecutive positions of a digit's run.
    for (uint i = lid; i < count; i += LOCAL_SIZE) {
        const uint sorted_key = tile_keys[i];
        const uint position = digit_base[DIGIT(sorted_key, shift)] + i;
        keys_out[position] = sorted_key;
        values_out[position] = tile_values[i];
    }
}

// Sorts `len` <= TILE_LEN pairs in place with one work-group: every pass of
// scatter_digits within the one tile, in local memory, then one write. A
// short sort (the fluid of a small scene) is then one launch instead of a
// count, a scan and a scatter per pass.
__kernel __attribute__((reqd_work_group_size(LOCAL_SIZE, 1, 1)))
void sort_tile(__global uint* keys, __global uint* values, const uint len, const uint passes)
{
    __local uint tile_keys[TILE_LEN];
    __local uint tile_values[TILE_LEN];
    __local uint digit_counts[RADIX_BUCKETS * LOCAL_SIZE];
    __local uint sums[LOCAL_SIZE];
    const uint lid = get_local_id(0);
    for (uint i = lid; i < len; i += LOCAL_SIZE) {
        tile_keys[i] = keys[i];
        tile_values[i] = values[i];
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    for (uint pass = 0; pass < passes; ++pass) {
        const uint shift = pass * RADIX_BITS;
        // each work-item takes its run, in the order of the last pass (stable);
        // every run is read before the scan's first barrier, so placing the
        // runs at their ranks after it may overwrite the tile
        clear_digit_counts(digit_counts);
        uint key[SORT_ITEMS];
        uint value[SORT_ITEMS];
        take_run(tile_keys, tile_values, len, shift, key, value, digit_counts);
        tile_scan_exclusive(digit_counts, RADIX_BUCKETS, sums);
        place_run(tile_keys, tile_values, len, shift, key, value, digit_counts);
        barrier(CLK_LOCAL_MEM_FENCE);
    }
    for (uint i = lid; i < len; i += LOCAL_SIZE) {
        keys[i] = tile_keys[i];
        values[i] = tile_values[i];
    }
}
