"""The README's comparison table (paper, new, peers) from a `brdfx bench --json` file.

    brdfx bench --json bench.json && python tools/comparison_table.py bench.json

Per method: the lobe cost relative to pow measured in the same run (closed-form and
literal coefficients where the method has them), and the float32 errors as compiled
(epicenter max relative / lobe max absolute) at n = 1, 10, 25, 100, 256, 1000, 1e4.
"""
import json
import sys

NS = (1.0, 10.0, 25.0, 100.0, 256.0, 1000.0, 10000.0)


def main(path):
    data = json.load(open(path))
    rows = {m["id"]: m for m in data["methods"]}
    print(f"measured on {data['renderer']} ({data['date'][:10]}; "
          f"{'quick' if data['quick'] else 'full'} run)\n")
    head = ["method", "x pow (computed coeff.)", "x pow (literal, n = 100)"]
    head += [f"n = {n:g}" for n in NS]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for m in data["methods"]:
        if not m.get("primary"):
            continue
        literal = next((r for k, r in rows.items()
                        if k.startswith(m["name"] + "/literal")), None)
        cells = [m["name"], f"{m['cost_vs_pow']:.2f}",
                 f"{literal['cost_vs_pow']:.2f}" if literal else "-"]
        errs = {e["n"]: e for e in m["errors"] if e["precision"] == "float32"}
        for n in NS:
            e = errs.get(n)
            cells.append(f"{e['epicenter_max_rel']:.1e} / {e['lobe_max_abs']:.1e}" if e else "-")
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "brdfx-out/bench/bench.json")
