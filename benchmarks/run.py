"""Run the benchmark for the bundled robots (or those named) and print the tables.

    python benchmarks/run.py [puma560 panda ...] [--quick]
"""
import sys

from symdyn.benchmark import format_report, run_benchmark

if __name__ == "__main__":
    quick = "--quick" in sys.argv
    names = [a for a in sys.argv[1:] if not a.startswith("--")] or ["puma560", "ur5", "panda"]
    for name in names:
        print(format_report(run_benchmark(name, quick=quick)))
        print()
