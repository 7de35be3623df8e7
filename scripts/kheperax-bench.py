#!/usr/bin/env python3
r"""Kheperax's mazes on this machine, beside neurogen's maze task (docs/performance.md).

(a) Robot-steps per second: a batch of random policies living whole episodes, timed after JAX has
compiled it, as `neurogen bench --only maze` times the same batch; the CPU time over the wall time
says how many cores JAX kept busy. (b) MAP-Elites (QDax) after a number of evaluations, as
`neurogen evolve --config assets/experiments/maze-kheperax.toml` runs it: its QD-score (QDax adds
`qd_offset` per filled cell; neurogen's `qd_score_offset = -0.5` is the standard task's 0.5),
coverage (percent of cells filled), filled cells and max fitness.

Kheperax is not a dependency of neurogen: install it in a virtual environment of its own, with
Kheperax 0.2.0's pins (plain `pip install kheperax` resolves to qdax 0.5, whose MAP-Elites takes a
scoring function of 3 results where Kheperax's gives 4, and to a mujoco-mjx that needs a newer jax):

  python3.11 -m venv ~/.cache/kheperax-venv
  ~/.cache/kheperax-venv/bin/pip install -c scripts/kheperax-constraints.txt kheperax==0.2.0

--task picks Kheperax's task, --map its map (`quad_<name>` = kheperax.tasks.quad.make_quad_config
of the map, as examples/final_distance/final_distance_me_training.py builds it). Defaults for
each task follow Kheperax 0.2.0's own MAP-Elites example of that task; every one of them uses
hidden layers (8,), lasers_return_minus_one_if_out_of_range=True, grid 50x50, iso_sigma=0.2,
line_sigma=0.0, batch 2048:
  standard        KheperaxTask, KheperaxConfig.get_default_for_map (get_default() for the
                  standard map), episode_length=250, qd_offset=0.5 (examples/main/me_training.ipynb).
  target          TargetKheperaxTask, TargetKheperaxConfig.get_default_for_map, episode_length=1000
                  (the config's), qd_offset=episode_length*sqrt(2)
                  (examples/target/target_me_training.py; it runs the standard map).
  final_distance  FinalDistKheperaxTask, TargetKheperaxConfig.get_default_for_map, episode_length=250,
                  qd_offset=sqrt(2)*100+episode_length
                  (examples/final_distance/final_distance_me_training.py; it runs quad_standard).
--episode-length and --qd-offset override them (the target and final-distance offsets follow
--episode-length). The descriptor space, and so the grid, is the config's limits: (0,0)-(1,1),
(-1,-1)-(1,1) for the quad maps. The offsets bound every plain-map fitness from below (target:
-episode_length*sqrt(2); final distance: -episode_length-100*sqrt(2)), not the quad maps', where
the target (kept from the plain map) can be up to 2.69 away (quad_pointmaze): a cell can count
below zero there.

--evaluations counts the initial batch: N evaluations = the initial batch + N/batch - 1 updates.
(The examples run num_evaluations // batch updates after the initial batch: their 1e6 is
--evaluations 1001472, 488 updates.) For the target and final-distance tasks the random keys are
split as those examples split them (task, initial genotypes, one unused split, MAP-Elites), so a
run with --seed 42 is the example's run stopped after that many updates; the throughput
benchmark (a) then draws its keys apart. The standard task keeps this script's original keys.

Usage, from the repository's root:
  ~/.cache/kheperax-venv/bin/python scripts/kheperax-bench.py --episode-length 1000 --evaluations 0
  ~/.cache/kheperax-venv/bin/python scripts/kheperax-bench.py --bench-repeats 0 --evaluations 40960 --seed 42
  ~/.cache/kheperax-venv/bin/python scripts/kheperax-bench.py --task target --map standard \
      --bench-repeats 0 --evaluations 40960 --seed 42
  ~/.cache/kheperax-venv/bin/python scripts/kheperax-bench.py --task target --map snake \
      --bench-repeats 0 --evaluations 40960 --seed 42
  ~/.cache/kheperax-venv/bin/python scripts/kheperax-bench.py --task final_distance \
      --map quad_standard --bench-repeats 0 --evaluations 40960 --seed 42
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


TASKS = ("standard", "target", "final_distance")
MAPS = ("standard", "pointmaze", "snake", "quad_standard", "quad_pointmaze", "quad_snake")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", choices=TASKS, default="standard",
                   help="Kheperax's task: KheperaxTask, TargetKheperaxTask, FinalDistKheperaxTask")
    p.add_argument("--map", choices=MAPS, default="standard",
                   help="Kheperax's map; quad_<name> = make_quad_config of <name>")
    p.add_argument("--evaluations", type=int, default=20480,
                   help="MAP-Elites evaluation budget, counting the initial batch (0 = skip ME)")
    p.add_argument("--batch", type=int, default=2048,
                   help="policies per batch (throughput benchmark and ME)")
    p.add_argument("--seed", type=int, default=42)
    p.add_argument("--episode-length", type=int, default=None,
                   help="default: 250 (standard, examples/main/me_training.ipynb), 1000 (target, "
                        "the config's), 250 (final_distance, its example)")
    p.add_argument("--bench-repeats", type=int, default=3,
                   help="timed batch rollouts after the JIT warm-up (0 = skip benchmark)")
    p.add_argument("--grid", type=int, default=50, help="grid is GRID x GRID")
    p.add_argument("--iso-sigma", type=float, default=0.2)
    p.add_argument("--line-sigma", type=float, default=0.0)
    p.add_argument("--qd-offset", type=float, default=None,
                   help="default: 0.5 (standard), episode_length*sqrt(2) (target), "
                        "sqrt(2)*100+episode_length (final_distance), as the examples set them")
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
    from kheperax.tasks.final_distance import FinalDistKheperaxTask
    from kheperax.tasks.main import KheperaxTask
    from kheperax.tasks.quad import make_quad_config
    from kheperax.tasks.target import TargetKheperaxConfig, TargetKheperaxTask

    ncores = len(os.sched_getaffinity(0))
    print(f"kheperax {kheperax.__version__}, jax {jax.__version__}, devices {jax.devices()}, "
          f"cores available to process: {ncores}")

    # The config as each task's example builds it (module docstring).
    config_class = KheperaxConfig if args.task == "standard" else TargetKheperaxConfig
    task_class = {"standard": KheperaxTask, "target": TargetKheperaxTask,
                  "final_distance": FinalDistKheperaxTask}[args.task]
    if args.map == "standard" and args.task == "standard":
        cfg = KheperaxConfig.get_default()
    elif args.map.startswith("quad_"):
        cfg = make_quad_config(config_class.get_default_for_map(args.map[len("quad_"):]))
    else:
        cfg = config_class.get_default_for_map(args.map)
    if args.episode_length is not None:
        cfg.episode_length = args.episode_length
    elif args.task in ("standard", "final_distance"):
        cfg.episode_length = 250
    # else target: the config's own, 1000 (config.py:31), as target_me_training.py keeps it
    cfg.mlp_policy_hidden_layer_sizes = (8,)
    cfg.robot = cfg.robot.replace(
        lasers_return_minus_one_if_out_of_range=not args.lasers_max_range)
    if args.qd_offset is not None:
        qd_offset = args.qd_offset
    elif args.task == "standard":
        qd_offset = 0.5
    elif args.task == "target":
        qd_offset = cfg.episode_length * jnp.sqrt(2)  # target_me_training.py:88
    else:
        qd_offset = jnp.sqrt(2) * 100 + cfg.episode_length  # final_distance_me_training.py:99
    qd_offset = float(qd_offset)  # the f32 value the examples' jnp expression gives
    # The standard task keeps this script's original key sequence; the other two follow their
    # examples' (task, initial genotypes, an unused split, MAP-Elites), and the benchmark and
    # the trace draw from a key of their own so that they do not shift it.
    example_keys = args.task != "standard"

    key = jax.random.PRNGKey(args.seed)
    key, sub = jax.random.split(key)
    env, policy_network, scoring_fn = task_class.create_default_task(cfg, random_key=sub)
    bench_key = jax.random.fold_in(jax.random.PRNGKey(args.seed), 1) if example_keys else None
    print(f"task={args.task} ({task_class.__name__}), map={args.map}, "
          f"episode_length={cfg.episode_length}, obs_size={env.observation_size}, "
          f"action_size={env.action_size}, batch={args.batch}, "
          f"lasers no-hit value={'max_range' if args.lasers_max_range else '-1'}"
          + (f", target {tuple(float(v) for v in cfg.target_pos)} radius {cfg.target_radius}"
             if args.task != "standard" else ""))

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
        if example_keys:
            bench_key, sub = jax.random.split(bench_key)
        else:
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
        if example_keys:
            key, _ = jax.random.split(key)  # the examples' "Init population" split, unused
        variation_fn = functools.partial(isoline_variation, iso_sigma=args.iso_sigma,
                                         line_sigma=args.line_sigma)
        emitter = MixingEmitter(mutation_fn=lambda x, y: (x, y), variation_fn=variation_fn,
                                variation_percentage=1.0, batch_size=args.batch)
        metrics_fn = functools.partial(default_qd_metrics, qd_offset=qd_offset)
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
        print(f"[ME] task {args.task}, map {args.map}: "
              f"grid {args.grid}x{args.grid} over {min_bd}..{max_bd}, iso_sigma="
              f"{args.iso_sigma}, line_sigma={args.line_sigma}, batch {args.batch}, "
              f"{iterations} iterations + init batch = {n_eval} evaluations, seed {args.seed}")
        extra = f"; first update incl. JIT {t_first:.2f} s" if iterations else ""
        print(f"[ME] wall: init {t_init:.2f} s, loop {t_loop:.2f} s{extra}")
        print(f"[ME] after {n_eval} evaluations: qd_score={float(m['qd_score']):.4f} "
              f"(qd_offset={qd_offset:.8g}), coverage={float(m['coverage']):.2f} % "
              f"(QDax reports percent), max_fitness={float(m['max_fitness']):.6f}, "
              f"filled cells={int(jnp.sum(repertoire.fitnesses > -jnp.inf))}/{args.grid ** 2}")


if __name__ == "__main__":
    main()
