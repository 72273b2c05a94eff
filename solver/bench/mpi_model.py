#!/usr/bin/env python3
"""A model of the distributed solver's parallel efficiency over a run
(issue #18; docs/performance/README.md, "The partitions' load over a Test
2 run, and a model of parallel efficiency").

Inputs, all measured (none of them is run here):
  --partitions CSV   bench_partition --csv: per part count, the halo bytes and
                     messages per cycle (max over the ranks) and METIS's time
  --load CSV         bench_partition --run ... --run-csv: per part count and
                     snapshot, the load max / mean over the ranks
  --cycles-per-us X  cycles per microsecond of the run on the partitioned mesh
  --t-element S      seconds per element-cycle on one core
  --particle-weight  what the load CSV was made with (a particle's cost in
                     element-cycles)
  --state-bytes B    bytes of state per element that a repartition moves

The model of one cycle on P ranks, at a snapshot:
  compute   t_element x (the busiest rank's load)
  halo      recv_msgs_max x latency + recv_bytes_max / bandwidth
  reduce    ceil(log2 P) x (n_allreduce x latency + 14 x 552 B / bandwidth)
            (n_allreduce: the step's minimum and its element, the try's
            first failure, the energy sums, the probes: 5 per cycle)
and one process's cycle is t_element x (the mesh's load summed), so the
efficiency is T_1 / (P T_P). A repartition at that snapshot would bring the
load imbalance back to the partition's initial one (owned + ghost work at
t = 0) and costs METIS's time plus the state of every element moved once
over the network (an upper bound: all of the rank's elements); it pays when
the cycles left in the run save more than that.

Networks assumed (stated, not measured): an InfiniBand HDR-class fabric
(1.5 us, 12 GB/s per rank) and 25 Gb Ethernet with TCP (15 us, 2.5 GB/s).

Usage:
  mpi_model.py --partitions part.csv [--mesh LABEL] --load load.csv --cycles-per-us 41.4 \\
               --t-element 6.6e-7 --particle-weight 0.9 [--csv out.csv]
"""
import argparse
import csv
import math
import sys

NETWORKS = (("infiniband_hdr", 1.5e-6, 12e9), ("ethernet_25g", 15e-6, 2.5e9))
N_ALLREDUCE = 5
REDUCE_BYTES = 14 * 552


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--partitions", required=True)
    ap.add_argument("--load", required=True)
    ap.add_argument("--cycles-per-us", type=float, required=True)
    ap.add_argument("--t-element", type=float, required=True)
    ap.add_argument("--particle-weight", type=float, required=True)
    ap.add_argument("--state-bytes", type=float, default=2900.0)
    ap.add_argument("--mesh", help="with a partitions CSV of several meshes (a 'mesh' column): this one's rows")
    ap.add_argument("--csv")
    a = ap.parse_args()

    parts = {int(r["parts"]): r for r in read(a.partitions) if a.mesh is None or r.get("mesh") == a.mesh}
    load = {}
    for r in read(a.load):
        load.setdefault(int(r["parts"]), []).append(r)
    rows = []
    for P, snaps in sorted(load.items()):
        pr = parts[P]
        n = float(pr["elements"])
        imb0 = float(pr["imbalance_work"])
        for net, lat, bw in NETWORKS:
            halo = float(pr["recv_msgs_max"]) * lat + float(pr["recv_bytes_max"]) / bw
            steps = math.ceil(math.log2(P)) if P > 1 else 0
            reduce = steps * (N_ALLREDUCE * lat + REDUCE_BYTES / bw)
            t1_sum = tp_sum = 0.0
            snaps = sorted(snaps, key=lambda r: float(r["time_us"]))
            end_us = float(snaps[-1]["time_us"])
            for k, r in enumerate(snaps):
                t_us = float(r["time_us"])
                fa = float(r["active_fraction"])
                one = a.t_element * n * (fa + a.particle_weight * (1 - fa))
                comp = a.t_element * float(r["load_max"])
                tp = comp + halo + reduce
                eff = one / (P * tp)
                # the cycles this snapshot stands for (to the next one)
                nxt = float(snaps[k + 1]["time_us"]) if k + 1 < len(snaps) else t_us
                cyc = (nxt - t_us) * a.cycles_per_us
                t1_sum += cyc * one
                tp_sum += cyc * tp
                gain = a.t_element * float(r["load_mean"]) * max(0.0, float(r["imbalance_load"]) - imb0)
                cost = float(pr["partition_s"]) + a.state_bytes * n / P / bw
                left = (end_us - t_us) * a.cycles_per_us
                rows.append({
                    "parts": P, "network": net, "time_us": t_us, "active_fraction": fa,
                    "imbalance_load": float(r["imbalance_load"]), "compute_s": comp, "halo_s": halo,
                    "reduce_s": reduce, "efficiency": eff,
                    "repartition_cost_s": cost, "repartition_gain_s_per_cycle": gain,
                    "repartition_break_even_cycles": cost / gain if gain > 0 else float("inf"),
                    "cycles_left": left,
                })
            eff_run = t1_sum / (P * tp_sum) if tp_sum > 0 else float("nan")
            print("%4d ranks, %-15s halo %.3g ms + reductions %.3g ms per cycle; efficiency at start %.3f, at end %.3f, "
                  "over the run %.3f" % (P, net, 1e3 * halo, 1e3 * reduce,
                                         [r for r in rows if r["parts"] == P and r["network"] == net][0]["efficiency"],
                                         rows[-1]["efficiency"], eff_run))
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            for r in rows:
                w.writerow({k: ("%.6g" % v if isinstance(v, float) else v) for k, v in r.items()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
