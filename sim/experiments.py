"""Seed 002's experiments in the arena: learning from humans (section 4.1) and the task
transfer rate of robot-to-robot teaching (section 5.2), with their confidence limits.

* :func:`learning_from_humans` -- "We performed 10 human-robot demonstration experiments ...
  evaluated each learned representation both by inspecting it structurally and by having the
  robot perform it" (9 of 10 in the paper, 95% CI [0.5552, 0.9975]). Here the scripted human
  (:func:`sim.human_teacher.delivery_script`) walks goals jittered by up to ``JITTER`` m, the
  learner's tracker has ``NOISE`` (deg, m), each learned network is compared with the one
  learned from the unjittered, noise-free demonstration
  (:func:`reasoning.network_structure.same_task`) and run (:func:`sim.episodes.run_network`).
* :func:`base_case` -- "a robot repeatedly executed one of the learned representations" (9 of
  10 in the paper).
* :func:`transfer_chain` -- one trial of section 5.2: robot teaches robot, each learner the
  next teacher, until a transmission fails; its TTR. :func:`geometric_ci` gives the mean and
  the confidence interval over trials (the paper: 2.5, 98% CI [1.4, 8]).

``benchmarks/bench_networks.py`` runs them and writes the figures to ``docs/performance.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

from kb.structures import BehaviorNetwork
from reasoning.network_structure import same_task, sequence, steps
from sim.episodes import Episode, run_network
from sim.human_teacher import delivery_script, human_teaches, jittered
from sim.robot_teacher import robot_teaches

NOISE = (2.0, 0.03)  # deg, m: the learner's and the runner's tracker noise in section 4.1's runs
JITTER = 0.15  # m: how far the human's walking goals move between demonstrations


# --------------------------------------------------------------------------- section 4.1


@dataclass
class Demonstration:
    """One of section 4.1's trials: a demonstration, the structural check, the run."""

    seed: int
    demo: Episode
    run: Episode
    same: bool  # structurally the same task as the reference

    @property
    def right(self) -> bool:
        """Learned and performed correctly (what the paper's 9 of 10 counts)."""
        return self.same and self.run.status == "success"

    def describe(self) -> str:
        """``ok/success``, or what went wrong: the steps learned and what the off-line filter
        dropped (a wrong structure), or why the run ended (a failed run)."""
        out = f"{'ok' if self.same else 'wrong'}/{self.run.status}"
        if not self.same:
            dropped = sorted({f"{d.behavior}: {d.reason}" for d in self.demo.learned.dropped})
            out += (" (learned " + " > ".join("+".join(g) for g in steps(self.demo.network))
                    + "; dropped " + ", ".join(dropped) + ")")
        elif self.run.status != "success":
            out += f" ({self.run.reason or 'no reason'})"
        return out


@dataclass
class LearningRate:
    """Section 4.1's experiment: the reference network and every trial."""

    reference: BehaviorNetwork
    trials: list[Demonstration] = field(default_factory=list)

    @property
    def structure_right(self) -> int:
        return sum(t.same for t in self.trials)

    @property
    def right(self) -> int:
        return sum(t.right for t in self.trials)


def reference_delivery(scenario) -> Episode:
    """The delivery demonstrated along the unjittered script, without tracker noise: the
    network every trial is compared with, and the one the base case runs."""
    return human_teaches(scenario, delivery_script(), "deliver the box")


def learning_from_humans(scenario, trials: int = 10, noise: tuple[float, float] = NOISE,
                         jitter: float = JITTER, reference: BehaviorNetwork | None = None,
                         on_trial: Callable[[Demonstration], None] | None = None
                         ) -> LearningRate:
    """Section 4.1: ``trials`` demonstrations of the delivery task (seeds 0, 1, ...: the
    jitter of the human's walk and the tracker noise), each learned network inspected and
    run by the robot with the same noise."""
    ref = reference or reference_delivery(scenario).network
    out = LearningRate(ref)
    for seed in range(trials):
        demo = human_teaches(scenario, jittered(delivery_script(), seed, jitter),
                             "deliver the box", seed=seed, noise=noise)
        run = run_network(demo.network, scenario, seed=seed, noise=noise)
        trial = Demonstration(seed, demo, run, same_task(demo.network, ref))
        out.trials.append(trial)
        if on_trial is not None:
            on_trial(trial)
    return out


def base_case(network: BehaviorNetwork, scenario, runs: int = 10,
              noise: tuple[float, float] = NOISE, first_seed: int = 100,
              on_run: Callable[[int, Episode], None] | None = None) -> list[Episode]:
    """Section 4.1's base case: one learned network run ``runs`` times (seeds
    ``first_seed``, ``first_seed + 1``, ...: the tracker noise)."""
    out = []
    for k in range(runs):
        run = run_network(network, scenario, seed=first_seed + k, noise=noise)
        out.append(run)
        if on_run is not None:
            on_run(first_seed + k, run)
    return out


# --------------------------------------------------------------------------- section 5.2


@dataclass
class Chain:
    """One trial of repeated robot-to-robot teaching: TTR is the number of the transmission
    that failed (a TTR of k: the task was passed on k - 1 times)."""

    ttr: int
    episodes: list[Episode]
    reason: str


def transfer_chain(reference: BehaviorNetwork, scenario_dict, seed: int,
                   noise: tuple[float, float], max_links: int = 12,
                   on_episode: Callable[[int, Episode], None] | None = None) -> Chain:
    """Teach robot to robot, each learner becoming the next teacher, until a transmission
    fails: the teacher does not complete the task, or the learner's network is not the task."""
    current = reference
    episodes = []
    for k in range(1, max_links + 1):
        ep = robot_teaches(current, scenario_dict, reference.label, seed=seed * 100 + k,
                           noise=noise)
        episodes.append(ep)
        if on_episode is not None:
            on_episode(k, ep)
        if ep.status != "success":
            return Chain(k, episodes, f"teacher {ep.status}")
        if not same_task(ep.network, reference):
            return Chain(k, episodes, "learned " + " > ".join(sequence(ep.network)))
        current = ep.network
    return Chain(max_links + 1, episodes, "no failure")


# --------------------------------------------------------------------------- confidence limits


def _root(f, lo: float = 0.0, hi: float = 1.0) -> float:
    """Where the increasing ``f`` crosses 0 on [lo, hi], by 100 bisections."""
    for _ in range(100):
        mid = (lo + hi) / 2
        if f(mid) > 0:
            hi = mid
        else:
            lo = mid
    return (lo + hi) / 2


def binomial_ci(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Exact (Clopper-Pearson) confidence limits for a success rate. For 9 of 10 at 95% this
    gives [0.5550, 0.9975]; seed 002's Paulson-Camp-Pratt approximation gave [0.5552, 0.9975]."""
    a = (1 - confidence) / 2

    def tail_ge(k: int, q: float) -> float:  # P(Bin(n, q) >= k)
        return sum(math.comb(n, i) * q ** i * (1 - q) ** (n - i) for i in range(k, n + 1))

    low = 0.0 if successes == 0 else _root(lambda q: tail_ge(successes, q) - a)
    # upper limit: P(Bin(n, q) <= successes) = a
    high = 1.0 if successes == n else _root(lambda q: a - (1 - tail_ge(successes + 1, q)))
    return low, high


def geometric_ci(ttrs: list[int], confidence: float = 0.98) -> tuple[float, float, float]:
    """Mean TTR and an exact confidence interval for the mean 1/p of a geometric distribution
    (support 1, 2, ...), from the sum of the observations (negative binomial; Clemans 1959).

    With n trials summing to s: P(S <= s | p) = P(Binomial(s, p) >= n), so the limits on p
    solve P(Binomial(s, p) >= n) = a/2 and P(Binomial(s - 1, p) <= n - 1) = a/2.
    """
    n, s = len(ttrs), sum(ttrs)
    a = (1 - confidence) / 2

    def binom_cdf(k: int, m: int, q: float) -> float:
        return sum(math.comb(m, i) * q ** i * (1 - q) ** (m - i) for i in range(0, k + 1))

    def solve(f):
        return _root(f, 1e-9, 1 - 1e-9)

    # large p makes S small. Upper limit: P(S >= s | p_up) = a; lower: P(S <= s | p_lo) = a
    p_up = 1.0 if s == n else solve(lambda q: a - binom_cdf(n - 1, s - 1, q))
    p_lo = solve(lambda q: (1 - binom_cdf(n - 1, s, q)) - a)
    mean = s / n
    return mean, 1.0 / p_up, 1.0 / p_lo
