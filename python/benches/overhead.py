"""The Python call's overhead over the CLI's on the same data: `imitate learn` on 7 CSV files
of 1000 x 2 (the LASA handwriting data's shape; synthetic curves as benches/learn.rs makes)
against `imitate.learn` on the same arrays with the model saved, timed alternately.

    python python/benches/overhead.py [--repeats 7] [--restarts 5] [--bin target/release/imitate]

Prints the median and the fastest of each and the overhead of Python's over the CLI's
(BENCHES.md, "From Python").
"""

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from conftest import curves, write_csvs  # noqa: E402

import imitate  # noqa: E402


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--restarts", type=int, default=5)
    parser.add_argument("--bin", default=str(Path(__file__).resolve().parents[2] / "target/release/imitate"))
    args = parser.parse_args()
    data = curves(7, 1000, 2)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        paths = write_csvs(tmp, data, ["s1", "s2"])
        cli_s, py_s = [], []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            subprocess.run([args.bin, "--quiet", "learn", *map(str, paths), "--out", str(tmp / "cli.json"),
                            "--restarts", str(args.restarts)], check=True)
            cli_s.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            arrays, columns = imitate.read_demonstrations(paths)
            model = imitate.learn(arrays, columns=columns, restarts=args.restarts)
            model.save(tmp / "py.json")
            py_s.append(time.perf_counter() - t0)
        same = (tmp / "cli.json").read_bytes() == (tmp / "py.json").read_bytes()
    for name, s in [("CLI imitate learn", cli_s), ("Python imitate.learn", py_s)]:
        print(f"{name:<22} median {statistics.median(s):.3f} s, fastest {min(s):.3f} s")
    print(f"overhead: median {100 * (statistics.median(py_s) / statistics.median(cli_s) - 1):+.1f} %, "
          f"fastest {100 * (min(py_s) / min(cli_s) - 1):+.1f} %; same model JSON: {same}")


if __name__ == "__main__":
    main()
