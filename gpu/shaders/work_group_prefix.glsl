// Exclusive prefix sums across a work group of GROUP_SIZE invocations (transition cells, apron samples).
shared uint prefix_total;
// Exclusive prefix of one value per invocation, in place; returns the total. Call from the whole work group.
shared uint prefix_values[GROUP_SIZE];
uint exclusive_prefix(uint value) {
    prefix_values[gl_LocalInvocationID.x] = value;
    barrier();
    if (gl_LocalInvocationID.x == 0u) {
        uint running = 0u;
        for (uint i = 0u; i < GROUP_SIZE; ++i) {
            uint v = prefix_values[i];
            prefix_values[i] = running;
            running += v;
        }
        prefix_total = running;
    }
    barrier();
    return prefix_total;
}
