// Exclusive prefix sums inside one work-group, in local memory, after
// Blelloch (1990), "Prefix sums and their applications": a work-efficient
// up-sweep (reduce) and down-sweep over a balanced tree.
//
// Shared by scan.cl and radix_sort.cl. The host defines LOCAL_SIZE, the
// work-group size, a power of two. Every work-item of the group must call
// these functions (they contain barriers).

// Scans the LOCAL_SIZE values of `sums` in place and returns their total to
// every work-item.
uint work_group_scan_exclusive(__local uint* sums)
{
    const uint lid = get_local_id(0);
    uint offset = 1;
    for (uint active = LOCAL_SIZE >> 1; active > 0; active >>= 1) {
        barrier(CLK_LOCAL_MEM_FENCE);
        if (lid < active) {
            const uint right = offset * (2 * lid + 2) - 1;
            sums[right] += sums[right - offset];
        }
        offset <<= 1;
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    const uint total = sums[LOCAL_SIZE - 1];
    barrier(CLK_LOCAL_MEM_FENCE);
    if (lid == 0) {
        sums[LOCAL_SIZE - 1] = 0;
    }
    for (uint active = 1; active < LOCAL_SIZE; active <<= 1) {
        offset >>= 1;
        barrier(CLK_LOCAL_MEM_FENCE);
        if (lid < active) {
            const uint right = offset * (2 * lid + 2) - 1;
            const uint left = right - offset;
            const uint left_sum = sums[left];
            sums[left] = sums[right];
            sums[right] += left_sum;
        }
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    return total;
}

// Scans the LOCAL_SIZE * items values of `data` in place and returns their
// total to every work-item. Work-item `lid` scans the `items` contiguous
// values from `lid * items` serially; the work-group then scans the
// work-items' sums (held in `sums`, LOCAL_SIZE values) and each work-item
// adds its offset back.
uint tile_scan_exclusive(__local uint* data, const uint items, __local uint* sums)
{
    const uint lid = get_local_id(0);
    __local uint* own = data + lid * items;
    barrier(CLK_LOCAL_MEM_FENCE);
    uint sum = 0;
    for (uint i = 0; i < items; ++i) {
        const uint value = own[i];
        own[i] = sum;
        sum += value;
    }
    sums[lid] = sum;
    const uint total = work_group_scan_exclusive(sums);
    const uint offset = sums[lid];
    for (uint i = 0; i < items; ++i) {
        own[i] += offset;
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    return total;
}
