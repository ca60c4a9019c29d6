"""A small load sweep from Python: slip and efficiency against the load torque.

    python examples/load_sweep.py OUT_DIR [--end-time SECONDS] [--torques 20,40,60] [--workers N]

Each point is a full multibody run on a local process; rerunning skips the points already in
OUT_DIR/sweep.csv. The run length may also come from PUSHBELT_END_TIME (the tests keep it short).
"""
import argparse
import os

import pushbelt


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="sweep folder")
    parser.add_argument("--end-time", type=float,
                        default=float(os.environ.get("PUSHBELT_END_TIME", "0.1")))
    parser.add_argument("--torques", default="20,40,60", help="load torques [N m], comma separated")
    parser.add_argument("--workers", type=int, default=None,
                        help="processes (default: one per core)")
    args = parser.parse_args(argv)

    case = pushbelt.default_case().with_({"solver.end_time": args.end_time})
    torques = [float(t) for t in args.torques.split(",")]
    table = pushbelt.sweep(case, grid={"operating.load_torque": torques}, out=args.out,
                           workers=args.workers)
    print(f"{'torque [N m]':>12} {'slip [%]':>9} {'efficiency [%]':>15}  status")
    for row in table:
        slip, eff = row["slip"], row["efficiency"]
        print(f"{row['operating.load_torque']:12.1f} "
              f"{'-' if slip is None else f'{100 * slip:9.3f}':>9} "
              f"{'-' if eff is None else f'{100 * eff:15.2f}':>15}  {row['status']}")


if __name__ == "__main__":
    main()
