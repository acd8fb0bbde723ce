"""Behavior networks (seed 002): learning cost, activation-step cost, delivery speed, and the
task transfer rate of robot-to-robot teaching.

    python benchmarks/bench_networks.py                 # everything, TTR over 10 trials
    python benchmarks/bench_networks.py --quick         # small sizes, 2 trials, no TTR: a minute
    python benchmarks/bench_networks.py --append docs/performance.md
    python benchmarks/bench_networks.py --learning-rate-only   # section 4.1 alone
    python benchmarks/bench_networks.py --ttr-only [--noise 2,0.03]   # section 5.2 alone

Targets (issue 5): learning from a 10-minute trace at 10 Hz with 30 behaviors in < 1 s; one
activation-spreading step over a 100-node network in < 1 ms; the delivery task headless >= 10x
faster than real time. The TTR experiment repeats robot-to-robot transmissions of the
visiting-targets task (fig. 6) with seeded sensor noise until one fails and reports the mean
and the 98% confidence interval of the geometric distribution next to the paper's 2.5
[1.4, 8]. Progress goes to stderr.

Growth (issue 7): learning cost against trace length (frames at 10 Hz, 30 behaviors) and against
the number of behaviors (10-minute traces), and one activation step against network size; each a
median of several runs, written with the other figures to ``benchmarks/results/networks.json``
(``benchmarks/plots.py`` charts them).
"""

from __future__ import annotations

import argparse
import platform
import random
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from results_io import machine, write_results  # noqa: E402

from reasoning.activation import NetworkRun, spread  # noqa: E402
from reasoning.behavior_network import learn_network, trace_from_intervals  # noqa: E402


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def synthetic_trace(minutes: float, hz: float, behaviors: int, seed: int = 0) -> dict:
    """A long demonstration: each behavior's effects hold over a few random intervals."""
    rng = random.Random(seed)
    end = minutes * 60
    spans = {}
    for b in range(behaviors):
        t, out = rng.uniform(0, 30), []
        while t < end:
            length = rng.uniform(1, 25)
            out.append((t, min(end, t + length), {"angle": rng.uniform(0, 180),
                                                  "distance": rng.uniform(0.3, 2.5)}))
            t += length + rng.uniform(5, 90)
        spans[f"Track(t{b})"] = out
    marks = [rng.uniform(0, end) for _ in range(int(minutes * 6))]
    return trace_from_intervals(spans, 1.0 / hz, end, salient=marks)


def time_learning(minutes: float, behaviors: int, repeat: int) -> dict:
    """Median seconds of ``learn_network`` on one synthetic trace, with what it learned."""
    trace = synthetic_trace(minutes, 10, behaviors)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        learned = learn_network(trace, "bench")
        times.append(time.perf_counter() - t0)
    return {"minutes": minutes, "behaviors": behaviors, "frames": len(trace["frames"]),
            "nodes": len(learned.network.nodes), "links": len(learned.network.links),
            "median_s": statistics.median(times), "runs": repeat, "min_s": min(times)}


def bench_learning(rows: list, quick: bool) -> dict:
    """Learning cost as the trace grows: longer traces (30 behaviors), then more behaviors
    (10 minutes); the 10-minute, 30-behavior trace is issue 5's target."""
    frames = []
    for minutes in ([1, 3, 10] if quick else [1, 3, 10, 30, 60]):
        r = time_learning(minutes, 30, 3)
        frames.append(r)
        rows.append((f"learn_network: {minutes} min at 10 Hz, 30 behaviors ({r['frames']} "
                     f"frames -> {r['nodes']} nodes, {r['links']} links)",
                     f"{r['median_s'] * 1000:.0f} ms", "< 1 s" if minutes == 10 else ""))
        log(f"learning {minutes} min x 30 behaviors: {r['median_s']:.3f} s")
    behaviors = []
    for n in ([3, 10, 30] if quick else [3, 10, 30, 100, 300]):
        r = time_learning(10, n, 3)
        behaviors.append(r)
        if n != 30:
            rows.append((f"learn_network: 10 min at 10 Hz, {n} behaviors ({r['frames']} frames "
                         f"-> {r['nodes']} nodes, {r['links']} links)",
                         f"{r['median_s'] * 1000:.0f} ms", ""))
        log(f"learning 10 min x {n} behaviors: {r['median_s']:.3f} s")
    return {"learning_frames": frames, "learning_behaviors": behaviors}


def chain_network(n: int):
    """A learned-looking network of ``n`` behaviors: overlapping neighbours, all-pairs links."""
    spans = {f"Track(t{i})": [(10 * i, 10 * i + 14)] for i in range(n)}
    return learn_network(trace_from_intervals(spans, 1.0, 10 * n + 20), "chain",
                         min_duration=1).network


def time_activation(n: int, steps: int = 200) -> dict:
    """Median milliseconds of one ``NetworkRun.step`` (spreading + activation rule) and of the
    spreading alone, over a chain network of ``n`` behaviors with random met conditions.

    Every timed step starts from a run where nothing is achieved yet: a run left going would
    soon have achieved every node of a small network (then a step has nothing to spread), and
    sizes would be compared in different states."""
    net = chain_network(n)
    run = NetworkRun(net)
    ids = [nd.id for nd in net.nodes if nd.id != "Init"]
    rng = random.Random(1)
    states = [{i: rng.random() < 0.3 for i in ids} for _ in range(steps)]
    times = []
    for met in states:
        run.achieved, run.active = set(), set()
        t0 = time.perf_counter()
        run.step(met)
        times.append(time.perf_counter() - t0)
    ix = run.index
    met_set = frozenset(i for i, v in states[0].items() if v)
    spread_times = []
    for _ in range(steps):
        t0 = time.perf_counter()
        spread(ix, met_set, frozenset(), frozenset())  # nothing achieved, as above
        spread_times.append(time.perf_counter() - t0)
    return {"nodes": len(ids), "links": len(net.links), "steps": steps,
            "step_median_ms": statistics.median(times) * 1e3,
            "spread_median_ms": statistics.median(spread_times) * 1e3}


def bench_activation(rows: list, quick: bool) -> dict:
    out = []
    for n in ([10, 30, 100] if quick else [10, 30, 100, 300]):
        r = time_activation(n)
        out.append(r)
        rows.append((f"activation: one step over {r['nodes']} nodes, {r['links']} links "
                     "(spreading + rule)", f"{r['step_median_ms']:.3f} ms",
                     "< 1 ms" if n == 100 else ""))
        log(f"activation {n} nodes: step {r['step_median_ms']:.3f} ms, spreading "
            f"{r['spread_median_ms']:.3f} ms")
    return {"activation": out}


def bench_delivery(rows: list) -> dict:
    from sim.episodes import run_network
    from sim.human_teacher import delivery_script, human_teaches
    from sim.worlds import arena
    demo = human_teaches(arena.SCENARIO, delivery_script(), "deliver the box")
    rows.append(("delivery demonstration (human teacher, learner watching)",
                 f"{demo.sim_time:.0f} sim s in {demo.wall_time:.1f} s = "
                 f"{demo.sim_time / demo.wall_time:.0f}x real time", ""))
    run = run_network(demo.network, arena.SCENARIO)
    rows.append((f"delivery run by the learned network ({run.status})",
                 f"{run.sim_time:.0f} sim s in {run.wall_time:.1f} s = "
                 f"{run.sim_time / run.wall_time:.0f}x real time", ">= 10x"))
    log(f"delivery {run.status} {run.sim_time:.1f} sim s, {run.wall_time:.2f} s wall")
    return {"delivery": {"demonstration_sim_s": demo.sim_time, "demonstration_wall_s":
                         demo.wall_time, "run_status": run.status, "run_sim_s": run.sim_time,
                         "run_wall_s": run.wall_time,
                         "run_real_time_factor": run.sim_time / run.wall_time}}


def bench_learning_rate(rows: list, trials: int, results: dict) -> list[str]:
    """Section 4.1, learning from humans (:func:`sim.experiments.learning_from_humans`):
    repeated demonstrations of the delivery task (the teacher's walking goals jittered by up
    to 15 cm, the learner's tracker noisy), each learned network inspected (same task?) and
    run; then one learned network run repeatedly (the base case)."""
    from sim import experiments as X
    from sim.worlds import arena

    def trial_done(t) -> None:
        log(f"human demonstration {t.seed + 1}/{trials}: {t.describe()}")

    ref = X.reference_delivery(arena.SCENARIO).network
    rate = X.learning_from_humans(arena.SCENARIO, trials, reference=ref, on_trial=trial_done)
    detail = [t.describe() for t in rate.trials]
    lo, hi = X.binomial_ci(rate.right, trials, 0.95)
    rows.append((f"learning from a human: {trials} demonstrations (walking goals jittered by "
                 f"up to {X.JITTER * 100:g} cm, tracker noise {X.NOISE[0]:g} deg / "
                 f"{X.NOISE[1] * 100:g} cm, seeds 0-{trials - 1}), structure right and run "
                 f"right", f"{rate.right}/{trials}, 95% CI [{lo:.3f}, {hi:.3f}]; "
                 f"{rate.structure_right}/{trials} structurally right",
                 "paper: 9/10, [0.5552, 0.9975]"))
    runs = X.base_case(ref, arena.SCENARIO, trials, on_run=lambda seed, run: log(
        f"base case seed {seed}: {run.status} {run.reason or ''}"))
    base_ok = sum(r.status == "success" for r in runs)
    blo, bhi = X.binomial_ci(base_ok, trials, 0.95)
    rows.append((f"base case: one learned network run {trials} times (seeds 100-"
                 f"{99 + trials})", f"{base_ok}/{trials}, 95% CI [{blo:.3f}, {bhi:.3f}]",
                 "paper: 9/10"))
    base_detail = [r.status + (f" ({r.reason})" if r.status != "success" else "")
                   for r in runs]
    results["learning_rate"] = {"trials": trials, "noise": list(X.NOISE), "jitter": X.JITTER,
                                "structure_right": rate.structure_right,
                                "structure_and_run_right": rate.right, "ci95": [lo, hi],
                                "run_sim_s": [round(t.run.sim_time, 1) for t in rate.trials],
                                "base_case_success": base_ok, "base_case_ci95": [blo, bhi],
                                "detail": detail, "base_case_detail": base_detail}
    return [f"- human demonstrations (structure/run), seeds 0-{trials - 1}: "
            f"{', '.join(detail)}; {rate.structure_right}/{trials} structurally right",
            f"- base case runs, seeds 100-{99 + trials}: {', '.join(base_detail)}"]


def bench_ttr(rows: list, trials: int, noises: list[tuple[float, float]],
              max_links: int, results: dict) -> list[str]:
    from sim import experiments as X
    from sim.human_teacher import human_teaches, visiting_script
    from sim.worlds import arena
    human = human_teaches(dict(arena.VISITING, robot=arena.VISITING_LEARNER),
                          visiting_script(), "visit the targets", props=False)
    lines = []
    results["ttr"] = []
    for noise in noises:
        ttrs, reasons, wall = [], {}, time.perf_counter()
        for seed in range(trials):
            chain = X.transfer_chain(human.network, arena.VISITING, seed, noise, max_links)
            ttrs.append(chain.ttr)
            key = chain.reason.split(" ")[0] + (" " + chain.reason.split(" ")[1]
                                                if chain.reason.startswith("teacher") else "")
            reasons[key] = reasons.get(key, 0) + 1
            log(f"noise {noise}: trial {seed + 1}/{trials} TTR {chain.ttr} ({chain.reason})")
        mean, lo, hi = X.geometric_ci(ttrs, 0.98)
        censored = sum(1 for t in ttrs if t > max_links)
        results["ttr"].append({"noise_deg": noise[0], "noise_m": noise[1], "trials": trials,
                               "max_links": max_links, "ttrs": ttrs, "mean": mean,
                               "ci98": [lo, hi], "ended_by": reasons})
        rows.append((f"TTR, sensor noise {noise[0]:g} deg / {noise[1] * 100:g} cm, "
                     f"{trials} chains", f"mean {mean:.2f}, 98% CI [{lo:.2f}, {hi:.2f}]",
                     "paper: 2.5 [1.4, 8]"))
        lines.append(f"- noise {noise[0]:g} deg / {noise[1] * 100:g} cm: TTRs {ttrs} "
                     f"(min {min(ttrs)}, max {max(ttrs)}, median {statistics.median(ttrs)}); "
                     f"mean {mean:.2f}, 98% CI [{lo:.2f}, {hi:.2f}]; ended by "
                     + ", ".join(f"{k} x{v}" for k, v in sorted(reasons.items()))
                     + (f"; {censored} chains reached the cap of {max_links} transmissions"
                        if censored else "")
                     + f" ({time.perf_counter() - wall:.0f} s)")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=None, help="10, or 2 with --quick")
    ap.add_argument("--max-links", type=int, default=10)
    ap.add_argument("--quick", action="store_true",
                    help="small sizes, 2 trials and no TTR chains unless --trials is given "
                         "(then one noise level)")
    ap.add_argument("--no-sim", action="store_true", help="only the pure algorithms")
    ap.add_argument("--no-ttr", action="store_true", help="skip the robot-to-robot chains")
    ap.add_argument("--learning-rate-only", action="store_true",
                    help="only section 4.1's experiment (human demonstrations learned and run, "
                         "and the base case)")
    ap.add_argument("--ttr-only", action="store_true",
                    help="only section 5.2's chains (all three noise levels, or --noise)")
    ap.add_argument("--noise", help="with --ttr-only: one noise level, DEG,METRES")
    ap.add_argument("--append", type=Path, help="append the figures to this markdown file")
    args = ap.parse_args()
    quick_ttr = args.trials is not None  # --quick skips the chains unless trials were asked
    if args.trials is None:
        args.trials = 2 if args.quick else 10
    if args.quick and not quick_ttr:
        args.no_ttr = True
    rows: list = []
    results: dict = {"machine": machine(), "quick": args.quick}
    if args.ttr_only:
        noises = ([tuple(float(v) for v in args.noise.split(","))] if args.noise
                  else [(0.0, 0.0), (2.0, 0.03), (5.0, 0.08)])
        lines = bench_ttr(rows, args.trials, noises, args.max_links, results)
        write_results("networks", results, merge=True)
        print("\n".join(["| measurement | result | target |", "| --- | --- | --- |"]
                        + [f"| {a} | {b} | {c} |" for a, b, c in rows] + [""] + lines))
        return
    if args.learning_rate_only:
        lines = bench_learning_rate(rows, args.trials, results)
        write_results("networks", results, merge=True)
        print("\n".join(["| measurement | result | target |", "| --- | --- | --- |"]
                        + [f"| {a} | {b} | {c} |" for a, b, c in rows] + [""] + lines))
        return
    from service.progress import progress
    stages = 2 + (0 if args.no_sim else 2 + (0 if args.no_ttr else 1))
    ttr_lines: list[str] = []
    with progress("behavior networks", total=stages) as bar:
        bar.update(0, note="learning")
        results.update(bench_learning(rows, args.quick))
        bar.advance(note="activation")
        results.update(bench_activation(rows, args.quick))
        if not args.no_sim:
            bar.advance(note="the delivery run")
            results.update(bench_delivery(rows))
            bar.advance(note="learning rate")
            ttr_lines += bench_learning_rate(rows, args.trials, results)
            noises = [(2.0, 0.03)] if args.quick else [(0.0, 0.0), (2.0, 0.03), (5.0, 0.08)]
            if not args.no_ttr:
                bar.advance(note="robot-to-robot chains")
                ttr_lines += bench_ttr(rows, args.trials, noises, args.max_links, results)
        bar.advance(note="")
    write_results("networks", results, merge=True)
    out = ["| measurement | result | target |", "| --- | --- | --- |"]
    out += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    text = "\n".join(out + ([""] + ttr_lines if ttr_lines else []))
    print(text)
    if args.append:
        header = (f"\n## Behavior networks (seed 002) -- benchmarks/bench_networks.py\n\n"
                  f"{time.strftime('%Y-%m-%d')}, {platform.processor() or platform.machine()}, "
                  f"Python {platform.python_version()}; `python benchmarks/bench_networks.py "
                  f"--trials {args.trials}`.\n\n")
        with open(args.append, "a") as fh:
            fh.write(header + text + "\n")


if __name__ == "__main__":
    main()
