#!/usr/bin/env python3
"""Kheperax's standard maze on this machine, beside neurogen's maze task (docs/performance.md).

(a) Robot-steps per second: a batch of random policies living whole episodes, timed after JAX has
compiled it, as `neurogen bench --only maze` times the same batch; the CPU time over the wall time
says how many cores JAX kept busy. (b) MAP-Elites (QDax) after a number of evaluations, as
`neurogen evolve --config assets/experiments/maze-kheperax.toml` runs it: its QD-score (QDax adds
`qd_offset`; neurogen's `qd_score_offset = -0.5` is the same 0.5), coverage and filled cells.

Kheperax is not a dependency of neurogen: install it in a virtual environment of its own, with
Kheperax 0.2.0's pins (plain `pip install kheperax` resolves to qdax 0.5, whose MAP-Elites takes a
scoring function of 3 results where Kheperax's gives 4, and to a mujoco-mjx that needs a newer jax):

  python3.11 -m venv ~/.cache/kheperax-venv
  ~/.cache/kheperax-venv/bin/pip install -c scripts/kheperax-constraints.txt kheperax==0.2.0

Task defaults follow Kheperax's own MAP-Elites example (examples/main/me_training.ipynb):
KheperaxConfig.get_default() (the standard maze), episode_length=250, hidden layers (8,),
lasers_return_minus_one_if_out_of_range=True, grid 50x50, iso_sigma=0.2, line_sigma=0.0,
qd_offset=0.5, batch 2048.

Usage, from the repository's root:
  ~/.cache/kheperax-venv/bin/python scripts/kheperax-bench.py --episode-length 1000 --evaluations 0
  ~/.cache/kheperax-venv/bin/python scripts/kheperax-bench.py --bench-repeats 0 --evaluations 40960 --seed 42
"""
from __future__ import annotations

import argparse
import functools
import os
import resource
import time
import warnings

warnings.simplefilter("ignore")
os.environ.setdefault("JAX_PLATFORMS", "cpu")


def cpu_seconds() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--evaluations", type=int, default=20480,
                   help="MAP-Elites evaluation budget, counting the initial batch (0 = skip ME)")
    p.add_argument("--batch", type=int, default=2048,
                   help="policies per batch (throughput benchmark and ME)")
    p.add_argument("--seed", type=int, default=42)
    p.add_argument("--episode-length", type=int, default=250,
                   help="250 = examples/main/me_training.ipynb; 1000 = KheperaxConfig default")
    p.add_argument("--bench-repeats", type=int, default=3,
                   help="timed batch rollouts after the JIT warm-up (0 = skip benchmark)")
    p.add_argument("--grid", type=int, default=50, help="grid is GRID x GRID")
    p.add_argument("--iso-sigma", type=float, default=0.2)
    p.add_argument("--line-sigma", type=float, default=0.0)
    p.add_argument("--qd-offset", type=float, default=0.5)
    p.add_argument("--lasers-max-range", action="store_true",
                   help="no-hit laser reading = max range (Robot default) instead of -1 (notebook)")
    p.add_argument("--trace", type=int, default=0,
                   help="print the first N steps of one rollout of a constant action")
    p.add_argument("--trace-action", type=str, default="0.5,1.0",
                   help="constant action for --trace, 'left,right' in [-1,1]")
    args = p.parse_args()

    import jax
    import jax.numpy as jnp
    from qdax.core.containers.mapelites_repertoire import compute_euclidean_centroids
    from qdax.core.emitters.mutation_operators import isoline_variation
    from qdax.core.emitters.standard_emitters import MixingEmitter
    from qdax.core.map_elites import MAPElites
    from qdax.utils.metrics import default_qd_metrics

    import kheperax
    from kheperax.tasks.config import KheperaxConfig
    from kheperax.tasks.main import KheperaxTask

    ncores = len(os.sched_getaffinity(0))
    print(f"kheperax {kheperax.__version__}, jax {jax.__version__}, devices {jax.devices()}, "
          f"cores available to process: {ncores}")

    cfg = KheperaxConfig.get_default()
    cfg.episode_length = args.episode_length
    cfg.mlp_policy_hidden_layer_sizes = (8,)
    cfg.robot = cfg.robot.replace(
        lasers_return_minus_one_if_out_of_range=not args.lasers_max_range)

    key = jax.random.PRNGKey(args.seed)
    key, sub = jax.random.split(key)
    env, policy_network, scoring_fn = KheperaxTask.create_default_task(cfg, random_key=sub)
    print(f"episode_length={cfg.episode_length}, obs_size={env.observation_size}, "
          f"action_size={env.action_size}, batch={args.batch}, "
          f"lasers no-hit value={'max_range' if args.lasers_max_range else '-1'}")

    def init_params(k, n):
        keys = jax.random.split(k, num=n)
        fake = jnp.zeros((n, env.observation_size))
        return jax.vmap(policy_network.init)(keys, fake)

    if args.trace:
        state = env.reset(jax.random.PRNGKey(0))
        step = jax.jit(env.step)
        a = jnp.array([float(v) for v in args.trace_action.split(",")])
        print(f"trace (action {args.trace_action}): step x y angle obs[laser-45 laser0 laser+45 bumpL bumpR] reward")
        for t in range(args.trace + 1):
            r = state.robot.posture
            print(f"  {t:4d} {float(r.x):.6f} {float(r.y):.6f} {float(r.angle):+.6f} "
                  + " ".join(f"{float(v):+.5f}" for v in state.obs)
                  + f" {float(state.reward):.3e}")
            state = step(state, a)

    # ---------------------------------------------------------------- (a) throughput
    if args.bench_repeats > 0:
        key, sub = jax.random.split(key)
        params = init_params(sub, args.batch)
        jscore = jax.jit(scoring_fn)
        t0 = time.perf_counter()
        f, d, _, _ = jscore(params, jax.random.PRNGKey(1))
        jax.block_until_ready((f, d))
        print(f"[bench] JIT compile + first call: {time.perf_counter() - t0:.2f} s")
        times, cpus = [], []
        for i in range(args.bench_repeats):
            k = jax.random.PRNGKey(100 + i)
            c0, t0 = cpu_seconds(), time.perf_counter()
            f, d, _, _ = jscore(params, k)
            jax.block_until_ready((f, d))
            times.append(time.perf_counter() - t0)
            cpus.append(cpu_seconds() - c0)
        steps = args.batch * cfg.episode_length
        best = min(times)
        cores_used = sum(cpus) / sum(times)
        sps = steps / best
        print(f"[bench] {args.bench_repeats} timed rollouts of {args.batch} random policies x "
              f"{cfg.episode_length} steps = {steps} robot-steps each "
              f"(policy MLP inference + env step, incl. reset & fitness/descriptor)")
        print(f"[bench] wall per rollout: " + ", ".join(f"{t:.3f}" for t in times) + " s")
        print(f"[bench] steps/s (best) = {sps:,.0f}; mean = {steps * len(times) / sum(times):,.0f}")
        print(f"[bench] process CPU-time/wall-time = {cores_used:.2f} cores used by JAX "
              f"(of {ncores} available)")
        print(f"[bench] steps/s per core = {sps / max(cores_used, 1e-9):,.0f} "
              f"(per used core); {sps / ncores:,.0f} (per available core)")
        print(f"[bench] random-policy fitness mean {float(f.mean()):.5f}, "
              f"descriptor x range [{float(d[:, 0].min()):.3f},{float(d[:, 0].max()):.3f}]")

    # ---------------------------------------------------------------- (b) MAP-Elites
    if args.evaluations > 0:
        iterations = max(args.evaluations // args.batch - 1, 0)
        key, sub = jax.random.split(key)
        init_variables = init_params(sub, args.batch)
        variation_fn = functools.partial(isoline_variation, iso_sigma=args.iso_sigma,
                                         line_sigma=args.line_sigma)
        emitter = MixingEmitter(mutation_fn=lambda x, y: (x, y), variation_fn=variation_fn,
                                variation_percentage=1.0, batch_size=args.batch)
        metrics_fn = functools.partial(default_qd_metrics, qd_offset=args.qd_offset)
        me = MAPElites(scoring_function=scoring_fn, emitter=emitter,
                       metrics_function=metrics_fn)
        min_bd, max_bd = env.behavior_descriptor_limits
        centroids = compute_euclidean_centroids(grid_shape=(args.grid, args.grid),
                                                minval=min_bd, maxval=max_bd)
        t0 = time.perf_counter()
        repertoire, emitter_state, key = me.init(init_variables, centroids, key)
        jax.block_until_ready(repertoire.fitnesses)
        t_init = time.perf_counter() - t0
        update_fn = jax.jit(me.update)
        t1 = time.perf_counter()
        for it in range(iterations):
            repertoire, emitter_state, metrics, key = update_fn(repertoire, emitter_state, key)
            if it == 0:
                jax.block_until_ready(repertoire.fitnesses)
                t_first = time.perf_counter() - t1
        jax.block_until_ready(repertoire.fitnesses)
        t_loop = time.perf_counter() - t1
        m = metrics_fn(repertoire)
        n_eval = args.batch * (1 + iterations)
        print(f"[ME] grid {args.grid}x{args.grid} over {min_bd}..{max_bd}, iso_sigma="
              f"{args.iso_sigma}, line_sigma={args.line_sigma}, batch {args.batch}, "
              f"{iterations} iterations + init batch = {n_eval} evaluations, seed {args.seed}")
        extra = f"; first update incl. JIT {t_first:.2f} s" if iterations else ""
        print(f"[ME] wall: init {t_init:.2f} s, loop {t_loop:.2f} s{extra}")
        print(f"[ME] after {n_eval} evaluations: qd_score={float(m['qd_score']):.4f} "
              f"(qd_offset={args.qd_offset}), coverage={float(m['coverage']):.2f} % "
              f"(QDax reports percent), max_fitness={float(m['max_fitness']):.6f}, "
              f"filled cells={int(jnp.sum(repertoire.fitnesses > -jnp.inf))}/{args.grid ** 2}")


if __name__ == "__main__":
    main()
