"""Run one case from Python and print its slip and efficiency (README "Python API").

    python examples/run_case.py [--end-time SECONDS] [--torque NM] [--out DIR]

The load ramp and the steady window follow the end time ("auto"); the summary says which were
used. The run length may also come from the environment variable PUSHBELT_END_TIME (the tests
keep it short).
"""
import argparse
import os

import pushbelt


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--end-time", type=float,
                        default=float(os.environ.get("PUSHBELT_END_TIME", "0.1")))
    parser.add_argument("--torque", type=float, default=60.0, help="load torque [N m]")
    parser.add_argument("--out", help="save the run here (summary.json, results.npz)")
    args = parser.parse_args(argv)

    case = pushbelt.default_case().with_({"operating.load_torque": args.torque,
                                          "solver.end_time": args.end_time})
    run = pushbelt.simulate(case, progress=True)
    s = run.summary
    print(f"load ramp {s['load_ramp_start']:.4g} s + {s['load_ramp_duration']:.4g} s, "
          f"steady window {s['window_start']:.4g}-{s['window_end']:.4g} s")
    print(f"slip {100 * s['slip']:.3f} %, efficiency {100 * s['efficiency']:.2f} %")
    if args.out:
        run.save(args.out)
        print(f"saved to {args.out}")


if __name__ == "__main__":
    main()
