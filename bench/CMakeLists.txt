# Google Benchmark programs; the numbers in the README come from these. They never fail on timing.
