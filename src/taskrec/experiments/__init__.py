"""The paper's experiments, the scenario generators and the boxing corpus that benchmarks and tests
use. The library never imports this package."""
