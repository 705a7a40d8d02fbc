"""What bench/'s Python scripts that compare builds share: the load average
recorded with their JSON, and an argument parser taking the builds to run."""
import argparse


def load_average():
    with open("/proc/loadavg") as f:
        return f.read().split()[:3]


def builds_parser(doc):
    """A parser with the script's docstring as its help and the builds (binaries) to run alternately."""
    p = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("binaries", nargs="+")
    return p
