# Benchmarks report ratios against a baseline measured in the same run (see README); none are timed tests.
