# benchmarks are added per component
