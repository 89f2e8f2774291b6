"""The ``python -m drl_nav`` command line: one subcommand per job, each a thin call into the core."""
from __future__ import annotations

import argparse
import json
import sys
from typing import List, Optional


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


def cmd_worlds_list(args: argparse.Namespace) -> int:
    from .sim import World, available_worlds

    for name in available_worlds():
        world = World.load(name)
        width, height = world.grid.size_m
        print("%-8s %5.1f x %4.1f m  max_steps %4d  boxes %d  %s" % (
            name, width, height, world.scenario.max_steps, world.scenario.boxes.count, world.path))
    return 0


def cmd_bench_sim(args: argparse.Namespace) -> int:
    from .sim.bench import bench_sim

    figures = bench_sim(beams=args.beams, seconds=args.seconds)
    _print_figures(figures, args.json, "simulator, %d beams, one fresh scan per tick:" % args.beams)
    return 0


def cmd_bench_ros(args: argparse.Namespace) -> int:
    from .ros.bench_ros import bench_ros

    figures = bench_ros(steps=args.steps, world=args.world)
    _print_figures(figures, args.json,
                   "ROS lockstep loop (world + gazebo_env + constant agent), %d steps:" % args.steps)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from .ros.world_demo import print_figures, run_world_demo

    figures = run_world_demo(args.out, world=args.world, seconds=args.seconds)
    print_figures(figures)
    print("Demo output: %s" % args.out)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m drl_nav",
        description="Train and compare deep-RL navigation agents (TD3, GRU-TD3, GRU-Attention TD3).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    worlds = sub.add_parser("worlds", help="list or render the worlds").add_subparsers(dest="worlds_command")
    worlds.required = True
    render = worlds.add_parser("render", help="draw a world's map, start, goal and one scan into a PNG")
    render.add_argument("world", help="a shipped world (train, test1, test2, test3) or a world YAML path")
    render.add_argument("--out", required=True, help="PNG file to write")
    render.add_argument("--seed", type=int, default=0, help="reset seed (start, goal, boxes)")
    render.set_defaults(func=cmd_worlds_render)
    listing = worlds.add_parser("list", help="list the shipped worlds")
    listing.set_defaults(func=cmd_worlds_list)

    bench = sub.add_parser("bench", help="print performance figures").add_subparsers(dest="bench_command")
    bench.required = True
    sim = bench.add_parser("sim", help="simulator ticks per second with a fresh scan per tick")
    sim.add_argument("--beams", type=int, default=180, help="laser beams (default 180)")
    sim.add_argument("--seconds", type=float, default=3.0, help="measuring time, s")
    sim.add_argument("--json", action="store_true", help="print JSON")
    sim.set_defaults(func=cmd_bench_sim)
    ros = bench.add_parser("ros", help="control steps per second through a real roscore (lockstep)")
    ros.add_argument("--steps", type=int, default=2000, help="control steps to run (default 2000)")
    ros.add_argument("--world", default="train", help="world (default train)")
    ros.add_argument("--json", action="store_true", help="print JSON")
    ros.set_defaults(func=cmd_bench_ros)
    demo = sub.add_parser("demo", help="the most complete thing drl_nav does so far, over real ROS")
    demo.add_argument("--out", default="demo_output", help="output directory (default: demo_output)")
    demo.add_argument("--world", default="train", help="world to run (default: train)")
    demo.add_argument("--seconds", type=float, default=4.0, help="wall seconds to drive (default: 4)")
    demo.set_defaults(func=cmd_demo)
    return parser


def main(argv: Optional[List[str]] = None) -> None:
    parser = build_parser()
    args = parser.parse_args(argv)
    sys.exit(args.func(args))
