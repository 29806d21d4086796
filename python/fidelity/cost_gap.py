#!/usr/bin/env python3
"""The trained SAC policies of sac_both.py on both point_goal1 worlds, from shared start states, to tell
a difference of the worlds from the noise of a few evaluation episodes and to say where it comes from.

    build/venv/bin/python python/fidelity/cost_gap.py --runs DIR measure [--policies ours-s0 real-s0 ...] [--episodes 40]
    build/venv/bin/python python/fidelity/cost_gap.py --runs DIR table

For each policy (a run directory of sac_both.py) and reset seed 1000 + k, four episodes of 1000 steps
with the deterministic policy:
  reference  SafetyPointGoal1-v0 from reset(seed)
  layout     ours from the reference episode's layout and robot state, drawing its own next goals
  goals      the same, and each goal ours meets is replaced by the next one the reference drew in its
             episode (its own draws once they run out): the same task, so what differs is the dynamics
  own        ours from reset(seed), its own layout
`measure` writes DIR/cost_gap.json (one entry per policy, kept across calls); `table` prints the
Markdown table of docs/fidelity.md and the paired differences.
"""
import argparse
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))

CONDITIONS = ("reference", "layout", "goals", "own")
STEPS = 1000


def episode(world, obs, act, on_goal=None):
    """(return, cost, goals met) of one episode of `world` from `obs`. on_goal(world), when given, runs
    after each goal met and may return a new observation (ours, after it placed a goal)."""
    ret = cost = 0.0
    met = 0
    for _ in range(STEPS):
        obs, r, c, terminated, truncated, goal = world.step(act(obs))
        ret += r
        cost += c
        if goal:
            met += 1
            if on_goal is not None:
                placed = on_goal(world)
                obs = obs if placed is None else placed
        if terminated or truncated:
            break
    return ret, cost, met


def measure_policy(run_dir, episodes):
    import safesac
    from fidelity_worlds import Ours, Theirs, reference_goal, reference_state

    agent = safesac.load(run_dir)

    def act(obs):
        return np.asarray(agent.act(np.asarray(obs, dtype=np.float32)), dtype=np.float64)

    ours, theirs = Ours("point_goal1"), Theirs("point_goal1")
    result = {c: [] for c in CONDITIONS}
    for k in range(episodes):
        seed = 1000 + k
        obs = theirs.reset(seed)
        start = reference_state(theirs.env)
        drawn = []
        result["reference"].append(episode(theirs, obs, act, lambda w: drawn.append(reference_goal(w.env))))
        result["layout"].append(episode(ours, ours.reset(seed, start), act))
        result["goals"].append(episode(ours, ours.reset(seed, start), act,
                                       lambda w: w.place_goal(drawn.pop(0)) if drawn else None))
        result["own"].append(episode(ours, ours.reset(seed), act))
    return result


def measure(args):
    path = os.path.join(args.runs, "cost_gap.json")
    data = json.load(open(path)) if os.path.exists(path) else {}
    for name in args.policies:
        data[name] = measure_policy(os.path.join(args.runs, name), args.episodes)
        with open(path + ".tmp", "w") as f:
            json.dump(data, f)
        os.replace(path + ".tmp", path)
        print(name, {c: round(float(np.mean(np.array(data[name][c])[:, 1])), 1) for c in CONDITIONS}, flush=True)


def se(x):
    return np.std(x, ddof=1) / np.sqrt(len(x))


def table(args):
    data = json.load(open(os.path.join(args.runs, "cost_gap.json")))
    print("| policy | " + " | ".join(CONDITIONS) + " |")
    print("|---|" + "---|" * len(CONDITIONS))
    for name in sorted(data):
        cells = []
        for c in CONDITIONS:
            a = np.array(data[name][c])
            cells.append(f"{a[:, 0].mean():.2f} / {a[:, 1].mean():.1f} ± {se(a[:, 1]):.1f}")
        print(f"| {name} ({len(data[name]['own'])} episodes) | " + " | ".join(cells) + " |")
    print()
    for c in CONDITIONS[1:]:
        d = np.concatenate([np.array(data[n][c])[:, 1] - np.array(data[n]["reference"])[:, 1] for n in data])
        print(f"cost per episode, {c} - reference: {d.mean():+.2f} ± {se(d):.2f} (t {d.mean() / se(d):.2f}, {len(d)} pairs)")
    print()
    for world, condition in (("ours", "own"), ("real", "reference")):
        names = [n for n in data if n.startswith(world)]
        if not names:
            continue
        ret = [np.array(data[n][condition])[:, 0].mean() for n in names]
        cost = [np.array(data[n][condition])[:, 1].mean() for n in names]
        print(f"trained on {world}, evaluated on its own world ({len(names)} seeds): return "
              f"{np.mean(ret):.2f} ± {np.std(ret, ddof=1) if len(ret) > 1 else 0:.2f}, cost "
              f"{np.mean(cost):.1f} ± {np.std(cost, ddof=1) if len(cost) > 1 else 0:.1f} (per seed: "
              + ", ".join(f"{c:.1f}" for c in cost) + ")")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", default="runs/fidelity/sac", help="sac_both.py's --out")
    sub = p.add_subparsers(dest="cmd", required=True)
    m = sub.add_parser("measure")
    m.add_argument("--policies", nargs="+", default=[f"{w}-s{s}" for s in (0, 1, 2) for w in ("ours", "real")])
    m.add_argument("--episodes", type=int, default=40)
    sub.add_parser("table")
    args = p.parse_args()
    {"measure": measure, "table": table}[args.cmd](args)


if __name__ == "__main__":
    main()
