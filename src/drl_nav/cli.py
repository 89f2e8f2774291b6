"""The ``python -m drl_nav`` command line: one subcommand per job, each a thin call into the core."""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from typing import Callable, List, Optional

DEBUG_ENV = "DRL_NAV_DEBUG"
"""Set to 1 for the traceback of every error, as ``--debug`` does."""


def _number(kind: Callable, minimum: float, inclusive: bool = True) -> Callable[[str], object]:
    """An argparse ``type``: ``kind`` (int or float) of at least (or, not inclusive, above) ``minimum``."""
    bound = "%s %g" % (">=" if inclusive else ">", minimum)
    name = "an integer" if kind is int else "a number"

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError("expected %s %s, got '%s'" % (name, bound, text)) from None
        if not math.isfinite(value) or value < minimum or (not inclusive and value == minimum):
            raise argparse.ArgumentTypeError("expected %s %s, got '%s'" % (name, bound, text))
        return value

    parse.__name__ = kind.__name__  # argparse names the type in its messages
    return parse


non_negative_int = _number(int, 0)
positive_int = _number(int, 1)
non_negative_float = _number(float, 0.0)
positive_float = _number(float, 0.0, inclusive=False)


def seed_list(text: str) -> List[int]:
    """``0,1,2`` as a list of non-negative seeds (an argparse type)."""
    try:
        return [non_negative_int(part.strip()) for part in text.split(",") if part.strip()]
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError("expected comma-separated integers >= 0, got '%s'" % text) from None


def _print_figures(figures: dict, as_json: bool, title: str) -> None:
    if as_json:
        print(json.dumps(figures, indent=2, sort_keys=True))
        return
    print(title)
    for key, value in figures.items():
        print("  %-28s %s" % (key, "%.1f" % value if isinstance(value, float) else value))


def cmd_worlds_render(args: argparse.Namespace) -> int:
    from .sim.render import save_world_png

    path = save_world_png(args.world, args.out, seed=args.seed)
    print("wrote %s" % path)
    return 0


def cmd_worlds_generate(args: argparse.Namespace) -> int:
    from .sim.families.cli import generate_from_cli

    for path in generate_from_cli(args.family, args.seed, args.out, size=args.size, count=args.count,
                                  config_path=args.config):
        print("wrote %s" % path)
    return 0


def cmd_worlds_import(args: argparse.Namespace) -> int:
    from .sim.importers.cli import import_from_cli

    return import_from_cli(args)


def cmd_worlds_list(args: argparse.Namespace) -> int:
    from .sim import World, available_worlds

    rows = []
    for name in available_worlds():
        world = World.load(name)
        width, height = world.grid.size_m
        movers = world.scenario.movers
        seeing = "" if movers.robot_gap is None else " (keep %g m from the robot)" % movers.robot_gap
        rows.append((name, "%5.1f x %4.1f m  max_steps %4d  boxes %d" % (
            width, height, world.scenario.max_steps, world.scenario.boxes.count),
            "movers %d%s" % (movers.count, seeing), world.path))
    widths = [max(len(row[i]) for row in rows) for i in range(3)] if rows else []
    for row in rows:
        print("  ".join(value.ljust(width) for value, width in zip(row, widths)) + "  " + row[3])
    return 0


def cmd_bench_sim(args: argparse.Namespace) -> int:
    from .sim.bench import bench_sim

    figures = bench_sim(beams=args.beams, seconds=args.seconds)
    _print_figures(figures, args.json, "simulator, %d beams, one fresh scan per tick:" % args.beams)
    return 0


def cmd_bench_resets(args: argparse.Namespace) -> int:
    from .sim.reset_bench import bench_resets, format_reset_figures

    worlds = [w for w in args.world.split(",") if w] if args.world else None
    figures = bench_resets(worlds, resets=args.resets, first_seed=args.seed)
    if args.json:
        print(json.dumps([row.as_dict() for row in figures], indent=2))
    else:
        print(format_reset_figures(figures))
    return 1 if any(row.failures for row in figures) else 0


def cmd_bench_ros(args: argparse.Namespace) -> int:
    from .ros.bench_ros import bench_ros

    figures = bench_ros(steps=args.steps, world=args.world)
    _print_figures(figures, args.json,
                   "ROS lockstep loop (world + gazebo_env + constant agent), %d steps:" % args.steps)
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    from .agents.runlog import training_summary
    from .training import train_from_cli

    result = train_from_cli(
        agent=args.agent, world=args.world, seed=args.seed, epochs=args.epochs, epoch_steps=args.epoch_steps,
        out=args.out, resume=args.resume, config_path=args.config, progress=not args.no_progress,
        overwrite=args.overwrite, init_from=args.init_from,
    )
    print(training_summary(args.agent, args.out, result.rows))  # the words agent_node's "finished" line has
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    from .eval.suites.registry import global_path_from_cli, recovery_from_cli

    global_path_from_cli(args)  # --lookahead without --global-path is refused before anything runs
    if args.suite:
        from .eval.suites.registry import suite_from_cli

        return suite_from_cli(args)
    from .eval.evaluate import evaluate

    models = [m for group in args.model for m in group.split(",") if m]
    evaluate(models, worlds=args.world, episodes=args.episodes, seed=args.seed, noise_std=args.noise_std,
             dropout=args.dropout, record_bags=args.record_bags, out=args.out, baseline=not args.no_baseline,
             noise_sweep_episodes=args.noise_sweep, progress=not args.no_progress, ros=args.ros, jobs=args.jobs,
             global_path=global_path_from_cli(args), recovery=recovery_from_cli(args))
    print("Report, figures and metrics: %s" % args.out)
    return 0


def cmd_bench_train(args: argparse.Namespace) -> int:
    from .agents.bench import bench_train, format_results

    results = bench_train(seconds=args.seconds)
    if args.wall_steps:
        from .agents.bench import bench_training_wall

        for agent, figures in bench_training_wall(epochs=args.wall_epochs, steps_per_epoch=args.wall_steps).items():
            results[agent].update(figures)
    if args.json:
        print(json.dumps(results, indent=2, sort_keys=True))
    else:
        print(format_results(results))
    return 0


def shipped_models() -> List[str]:
    """The trained policies shipped in ``models/<agent>/`` (those present), in the paper's order."""
    import os

    from .checkpoint_paths import checkpoint_in, shipped_model_dir

    names = ("td3", "gru_td3", "gru_attention_td3")
    return [os.path.normpath(shipped_model_dir(n)) for n in names if checkpoint_in(shipped_model_dir(n))]


def _barn_worlds_extra(barn_worlds: Optional[str]) -> dict:
    """``--barn-worlds`` as the generalization suite's setting (none: no BARN); {} when not given."""
    return {} if barn_worlds is None else {"barn_worlds": barn_worlds}


def cmd_experiment(args: argparse.Namespace) -> int:
    from .experiment import ExperimentError, run_experiment

    try:
        run_experiment([a for a in args.agents.split(",") if a], args.seeds,
                       args.out, worlds=args.world, epochs=args.epochs, epoch_steps=args.epoch_steps,
                       config_path=args.config, episodes=args.episodes, jobs=args.jobs, backend=args.backend,
                       ray_address=args.ray_address, retries=args.retries, progress=not args.no_progress,
                       suite=args.suite, suite_extra=_barn_worlds_extra(args.barn_worlds))
    except ExperimentError as error:
        print("python -m drl_nav experiment: %s" % error, file=sys.stderr)
        return 1
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    import os

    from .demo_generalist import run_generalist_demo
    from .eval.evaluate import evaluate
    from .ros.world_demo import print_figures, run_world_demo

    out = os.path.abspath(args.out)
    print("== 1. The world node over real ROS (headless roslaunch) ==")
    print_figures(run_world_demo(os.path.join(out, "ros"), world=args.world, seconds=args.seconds))
    models = shipped_models()
    print("\n== 2. The paper's test protocol: %s and the DWA baseline ==" % (
        ", ".join(os.path.basename(m) for m in models) or "no shipped models yet"))
    evaluate(models + ["dwa"], worlds="test1,test2,test3", record_bags=args.bags != 0, out=os.path.join(out, "eval"),
             progress=True, noise_sweep_episodes=args.noise_sweep, jobs=args.jobs,
             bag_episodes=None if args.bags < 0 else args.bags)
    print("\n== 3. The generalists beside the paper's models, in a generated world none trained in ==")
    run_generalist_demo(os.path.join(out, "generalist"), jobs=args.jobs)
    bags = [os.path.join(d, f) for d, _, files in os.walk(out) for f in files if f.endswith(".bag")]
    size = sum(os.path.getsize(b) for b in bags) + sum(
        os.path.getsize(os.path.join(d, f)) for d, _, files in os.walk(out) for f in files if not f.endswith(".bag"))
    print("\nDemo output (report.md, figures, %d rosbags; %.0f MB in all): %s" % (len(bags), size / 1e6, out))
    return 0


DEMO_BAG_EPISODES = 2
"""``demo --bags``: rosbags of the first 2 episodes of each agent and world (24 bags, not some 570)."""


JOBS_HELP = "worker processes for the in-process test episodes (default 0: one per CPU core)"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m drl_nav",
        description="Train and compare deep-RL navigation agents (TD3, GRU-TD3, GRU-Attention TD3).",
    )
    parser.add_argument("--debug", action="store_true",
                        help="print the traceback of any error (also accepted after the command; or %s=1)" % DEBUG_ENV)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    worlds = sub.add_parser("worlds", help="list or render the worlds").add_subparsers(dest="worlds_command")
    worlds.required = True
    render = worlds.add_parser("render", help="draw a world's map, start, goal and one scan into a PNG")
    render.add_argument("world", help="a shipped world (train, test1, test2, test3) or a world YAML path")
    render.add_argument("--out", required=True, help="PNG file to write")
    render.add_argument("--seed", type=non_negative_int, default=0, help="reset seed (start, goal, boxes)")
    render.set_defaults(func=cmd_worlds_render)
    gen = worlds.add_parser("generate", help="draw a world of a family (office, corridors, maze, pillars, open)")
    gen.add_argument("--family", required=True, help="office, corridors, maze, pillars or open")
    gen.add_argument("--seed", type=non_negative_int, default=0, help="world seed (the same seed draws the same world)")
    gen.add_argument("--size", type=float, nargs=2, metavar=("W", "H"), default=None,
                     help="map width and height, m, each 8-20 (default: drawn from the family's size_range)")
    gen.add_argument("--count", type=positive_int, default=1, help="worlds to write, seeds SEED..SEED+COUNT-1")
    gen.add_argument("--config", default=None, help="recipe YAML whose worlds.families.FAMILY sets the ranges")
    gen.add_argument("--out", required=True, help="folder for FAMILY_SEED.yaml + .pgm")
    gen.set_defaults(func=cmd_worlds_generate)
    imp = worlds.add_parser("import", help="a Gazebo SDF world or a SLAM / map_saver map into a drl_nav world")
    imp.add_argument("source", help="a Gazebo SDF world (.world, .sdf) or a map_server / map_saver YAML")
    imp.add_argument("--out", required=True, help="folder for NAME.yaml + NAME.pgm")
    imp.add_argument("--name", default=None, help="world name (default: the source's file name)")
    imp.add_argument("--resolution", type=float, default=None, help="SDF raster cell size, m (default 0.05)")
    imp.add_argument("--margin", type=float, default=None,
                     help="free space kept around an SDF world's obstacles, start and goal, m (default 1)")
    imp.add_argument("--start", type=float, nargs=3, metavar=("X", "Y", "YAW"), default=None,
                     help="fixed start pose, m, m, rad (default: random in the free space)")
    imp.add_argument("--goal", type=float, nargs=2, metavar=("X", "Y"), default=None,
                     help="fixed goal, m (default: random in the free space)")
    imp.add_argument("--max-steps", type=int, default=None, help="step limit (default: from the map's size)")
    imp.add_argument("--model-path", action="append", default=[],
                     help="folder searched first for <include> model:// URIs; repeatable")
    imp.add_argument("--include-non-static", action="store_true", help="also draw models that are not <static>")
    imp.set_defaults(func=cmd_worlds_import)
    listing = worlds.add_parser("list", help="list the shipped worlds")
    listing.set_defaults(func=cmd_worlds_list)

    bench = sub.add_parser("bench", help="print performance figures").add_subparsers(dest="bench_command")
    bench.required = True
    sim = bench.add_parser("sim", help="simulator ticks per second with a fresh scan per tick")
    sim.add_argument("--beams", type=int, default=180, help="laser beams (default 180)")
    sim.add_argument("--seconds", type=positive_float, default=3.0, help="measuring time, s")
    sim.add_argument("--json", action="store_true", help="print JSON")
    sim.set_defaults(func=cmd_bench_sim)
    tr = bench.add_parser("train", help="gradient updates/s and actor inference latency per agent")
    tr.add_argument("--seconds", type=positive_float, default=3.0, help="measuring time per learner, s")
    tr.add_argument("--wall-steps", type=non_negative_int, default=1000, metavar="K",
                    help="also time a real training run of --wall-epochs x K env steps per agent, evaluation "
                         "included, recipe vs config/fast.yaml: wall_s_per_100k_steps (0: skip; default 1000)")
    tr.add_argument("--wall-epochs", type=positive_int, default=3, help="epochs of that run (default 3)")
    tr.add_argument("--json", action="store_true", help="print JSON")
    tr.set_defaults(func=cmd_bench_train)
    ros = bench.add_parser("ros", help="control steps per second through a real roscore (lockstep)")
    ros.add_argument("--steps", type=positive_int, default=2000, help="control steps to run (default 2000)")
    ros.add_argument("--world", default="train", help="world (default train)")
    ros.add_argument("--json", action="store_true", help="print JSON")
    ros.set_defaults(func=cmd_bench_ros)
    resets = bench.add_parser("resets", help="reset every world many times; count the resets that fail (exit 1 if any)")
    resets.add_argument("--resets", type=positive_int, default=10000, help="resets per world (default 10000)")
    resets.add_argument("--world", default=None, help="comma-separated worlds (default: every shipped world)")
    resets.add_argument("--seed", type=non_negative_int, default=5000000, help="seed of the first reset")
    resets.add_argument("--json", action="store_true", help="print JSON")
    resets.set_defaults(func=cmd_bench_resets)
    train = sub.add_parser("train", help="train an agent in-process on NavEnv")
    train.add_argument("--agent", required=True, choices=("td3", "gru_td3", "gru_attention_td3"))
    train.add_argument("--world", default=None,
                       help="training world, or mix (default: train, or the recipe's worlds: mix)")
    train.add_argument("--seed", type=non_negative_int, default=None,
                       help="run seed (networks, exploration, replay, episodes; default: the recipe's trainer.seed, "
                            "else 0)")
    train.add_argument("--epochs", type=int, default=None, help="epochs (default: the recipe's)")
    train.add_argument("--epoch-steps", type=int, default=None, help="env steps per epoch (default: the recipe's)")
    train.add_argument("--out", required=True, help="run directory: log.csv, config.yaml, checkpoints/")
    train.add_argument("--resume", action="store_true", help="continue from OUT/checkpoints/last.pt")
    train.add_argument("--overwrite", action="store_true", help="replace a run already in OUT (default: refuse)")
    train.add_argument("--config", default=None,
                       help="YAML with 'agent:' and 'trainer:' sections overriding the recipe's defaults")
    train.add_argument("--init-from", default=None, metavar="MODEL",
                       help="start the networks from this model (a checkpoint, a model or run directory, a shipped "
                            "model's name; '{agent}': the agent's shipped paper model), e.g. to fine-tune it on your "
                            "worlds; the optimizers and replay start empty (default: the recipe's trainer.init_from)")
    train.add_argument("--no-progress", action="store_true", help="no progress bar")
    train.set_defaults(func=cmd_train)

    ev = sub.add_parser("evaluate", help="the paper's test protocol, metrics, figures and rosbags")
    ev.add_argument("--model", action="append", required=True,
                    help="a model directory (models/td3, a train --out DIR), a checkpoint .pt, a shipped model's name "
                         "(td3, gru_td3, gru_attention_td3, generalist/td3...), or 'dwa'; repeatable")
    ev.add_argument("--world", default="test1,test2,test3", help="comma-separated worlds or world YAML paths")
    ev.add_argument("--episodes", type=positive_int, default=None, help="episodes per world (default: the protocol's)")
    ev.add_argument("--seed", type=non_negative_int, default=20000, help="reset seed of episode 0 (default 20000)")
    ev.add_argument("--noise-std", type=non_negative_float, default=None,
                    help="laser range noise sigma for every episode, m")
    ev.add_argument("--dropout", type=non_negative_float, default=None,
                    help="laser dropout probability for every episode")
    ev.add_argument("--record-bags", action="store_true", help="write OUT/bags/<agent>/<world>/episode_XXX.bag")
    ev.add_argument("--ros", action="store_true",
                    help="play every agent's episodes, DWA's too, through the real nodes (a private roscore, "
                         "test.launch in lockstep) instead of in-process; no --record-bags then")
    ev.add_argument("--noise-sweep", type=non_negative_int, default=0, metavar="N",
                    help="also run the noise study with N episodes per setting")
    ev.add_argument("--jobs", type=non_negative_int, default=0, help=JOBS_HELP)
    ev.add_argument("--no-baseline", action="store_true", help="leave out the DWA baseline row")
    ev.add_argument("--no-progress", action="store_true", help="no progress output")
    ev.add_argument("--suite", default=None,
                    help="run a named suite instead of --world (barn: the BARN benchmark, see docs/barn.md)")
    ev.add_argument("--barn", default=None, metavar="DIR_OR_TARBALL",
                    help="--suite barn: BARN worlds folder or tarball (default: the shipped data/barn tarball)")
    ev.add_argument("--barn-worlds", default=None, metavar="SPEC",
                    help="--suite barn: all (default), train, validation (the named split), or indices like 1,5,10-20")
    ev.add_argument("--runs", type=positive_int, default=None,
                    help="--suite: runs per world (barn default 2: nominal + one with 0.02 m laser noise)")
    ev.add_argument("--global-path", nargs="?", const="map", choices=("map", "scan"), default=None,
                    help="steer every agent to a waypoint on a global route instead of straight to the goal; the "
                         "state stays the paper's 24 values (docs/global_path.md). map (the default): planned on "
                         "the world's map, laser marks included; scan: no map, only the walls the laser has seen")
    ev.add_argument("--lookahead", type=positive_float, default=None, metavar="M",
                    help="--global-path: the waypoint's distance along the route, m (default 2.0)")
    ev.add_argument("--recovery", action="store_true",
                    help="turn a learned agent in place towards the goal (or waypoint) when it has stood nearly still "
                         "for 4 s, as move_base's rotate recovery does (drl_nav.env.recovery; docs/recovery.md)")
    ev.add_argument("--footprint-radius", type=float, default=None,
                    help="--suite: robot footprint radius, m (default: the robot's 0.25; a Jackal: 0.33)")
    ev.add_argument("--out", required=True,
                    help="output directory (made if missing; an earlier evaluation's files there, bags included, "
                         "are replaced)")
    ev.set_defaults(func=cmd_evaluate)

    ex = sub.add_parser("experiment", help="train and evaluate every agent over several seeds: mean ± sd")
    ex.add_argument("--agents", default="td3,gru_td3,gru_attention_td3", help="comma-separated agents")
    ex.add_argument("--seeds", type=seed_list, default=seed_list("0,1,2"), help="comma-separated seeds")
    ex.add_argument("--world", default="test1,test2,test3", help="evaluation worlds")
    ex.add_argument("--epochs", type=positive_int, default=None, help="epochs per run (default: the recipe's)")
    ex.add_argument("--epoch-steps", type=positive_int, default=None,
                    help="env steps per epoch (default: the recipe's)")
    ex.add_argument("--episodes", type=positive_int, default=None,
                    help="evaluation episodes per world (default: protocol)")
    ex.add_argument("--config", default=None, help="recipe YAML, as for train")
    ex.add_argument("--suite", choices=("generalization",), default=None,
                    help="evaluate each run on the generalization suite instead of --world (--episodes: per "
                         "generated world, default 4)")
    ex.add_argument("--barn-worlds", default=None,
                    help="--suite generalization: BARN worlds (all, validation, 1-50, none; default all)")
    ex.add_argument("--jobs", type=non_negative_int, default=0, help=JOBS_HELP)
    ex.add_argument("--out", required=True, help="experiment directory (runs resume if present)")
    ex.add_argument("--backend", choices=("auto", "ray", "local"), default="auto",
                    help="where the (agent, seed) jobs run: ray (an embedded local Ray, one job per core, or the "
                         "cluster of --ray-address), local (one after the other here); auto: ray if installed")
    ex.add_argument("--ray-address", default=None, metavar="HOST:PORT",
                    help="an existing Ray cluster's head (default: $RAY_ADDRESS, else a local Ray)")
    ex.add_argument("--retries", type=non_negative_int, default=1,
                    help="reruns of a Ray job whose worker died (it resumes from last.pt; default 1)")
    ex.add_argument("--no-progress", action="store_true", help="no progress display")
    ex.set_defaults(func=cmd_experiment)

    demo = sub.add_parser("demo", help="the most complete thing drl_nav does so far, over real ROS")
    demo.add_argument("--out", default="demo_output", help="output directory (default: demo_output)")
    demo.add_argument("--world", default="train", help="world to run (default: train)")
    demo.add_argument("--seconds", type=positive_float, default=4.0, help="wall seconds to drive (default: 4)")
    demo.add_argument("--bags", type=int, default=DEMO_BAG_EPISODES, metavar="N",
                      help="rosbags of the first N test episodes of each agent and world (default %d; -1: every "
                           "episode, some 350 MB)" % DEMO_BAG_EPISODES)
    demo.add_argument("--noise-sweep", type=non_negative_int, default=20, metavar="N",
                      help="the noise study with N test1 episodes per setting (default 20; 0: off)")
    demo.add_argument("--jobs", type=non_negative_int, default=0, help=JOBS_HELP)
    demo.set_defaults(func=cmd_demo)
    return parser


def is_user_error(error: BaseException) -> bool:
    """Whether ``error`` is about what the user gave (a file, a key, a value), not a bug in drl_nav."""
    from .config import UserError

    user_os_errors = (FileNotFoundError, FileExistsError, IsADirectoryError, NotADirectoryError, PermissionError)
    return isinstance(error, (UserError,) + user_os_errors)


def error_line(error: BaseException) -> str:
    """The one line that :func:`main` prints for a user error."""
    if isinstance(error, OSError) and error.filename is not None and error.strerror:
        return "%s: %s" % (error.filename, error.strerror)
    return " ".join(str(error).split()) or type(error).__name__


def main(argv: Optional[List[str]] = None) -> None:
    """Run one command; a user error prints one line (``python -m drl_nav: error: ...``) and exits 1, with the
    traceback only under ``--debug`` (anywhere on the line) or ``DRL_NAV_DEBUG=1``; a bug shows its traceback."""
    argv = list(sys.argv[1:] if argv is None else argv)
    head = argv[:argv.index("--")] if "--" in argv else argv
    debug = "--debug" in head or os.environ.get(DEBUG_ENV) == "1"
    if "--debug" in head:
        argv.remove("--debug")
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code = args.func(args)
    except KeyboardInterrupt:
        if debug:
            raise
        print("%s: interrupted" % parser.prog, file=sys.stderr)
        code = 130
    except Exception as error:
        if debug or not is_user_error(error):
            raise
        print("%s: error: %s" % (parser.prog, error_line(error)), file=sys.stderr)
        code = 1
    sys.exit(code)
