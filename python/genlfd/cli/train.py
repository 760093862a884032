"""``genlfd train DIR -o MODEL``: learn a task model from a demonstration folder.

Frames ``image`` (default): candidate frames in the training images -> redundant-frame groups ->
lead frames (+ the hand frame when a hand is seen in every image) -> the relevant frames and
their orientations, judged on held-out demonstrations -> plain or ring model and its number of
components, judged the same way -> the final model on the relevant frames. Whatever is not given
as an option is chosen from the demonstrations, and the summary says what and why.
Frames ``known``: the folder's known frames (a simulator's recording). Writes the task model (docs/task-model-format.md) and prints a summary.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from genlfd._arguments import description, output_file, positive, seed
from genlfd.report.table import emit_json, format_table


def register(subparsers) -> None:
    p = subparsers.add_parser("train", help="train a task model on a demonstration folder",
                              description=description(__doc__))
    p.add_argument("folder", type=Path, help="demonstration folder (task.json + images + paths)")
    p.add_argument("-o", "--output", type=output_file, required=True, help="task model file to write (e.g. task.model)")
    p.add_argument("--frames", choices=("image", "known"), default="image",
                   help="where frames come from: the demonstration images (default), or the known frames a "
                   "simulator recorded (for comparison)")
    p.add_argument("--model", choices=("tpgmm", "ring"), default=None,
                   help="TP-GMM or ring TP-GMM (default: chosen on held-out demonstrations; rings only when "
                   "they beat the plain model by more than one standard error)")
    p.add_argument("--components", type=positive, default=None,
                   help="Gaussian components K (default: chosen on held-out demonstrations among 4, 6, 8, 10, 12: "
                   "the one of least held-out error)")
    p.add_argument("--n-relevant", default=None,
                   help="relevant frames among the leads: an integer, or 'auto' (the in-sample search decides); "
                   "default: one or two, chosen on held-out demonstrations")
    p.add_argument("--seed", type=seed, default=0, help="seed of EM and the relevant-frame search (default: 0)")
    p.add_argument("--detector", choices=("sift", "orb", "akaze"), default="sift")
    p.add_argument("--min-group-size", type=int, default=None,
                   help="image frames: smallest redundant-frame group whose lead may be relevant (default: 2, or 1 "
                   "when single keypoints do better on held-out demonstrations by more than one standard error)")
    p.add_argument("--timing", choices=("as-regressed", "constant-speed"), default=None,
                   help="how the reproduced path is timed (default: constant speed when that brings held-out "
                   "demonstrations closer by more than one standard error, never for demonstrations that hold still)")
    p.add_argument("--keep-inconsistent", action="store_true",
                   help="image frames: train on every training demonstration, even one whose image and path disagree")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    p.set_defaults(func=main)


def parse_n_relevant(text):
    """None (not given): one or two frames, chosen on held-out demonstrations; 'auto': the
    in-sample search decides; else a positive integer."""
    from genlfd.errors import InvalidInput

    if text is None:
        return None
    if text == "auto":
        return "auto"
    try:
        k = int(text)
    except ValueError:
        raise InvalidInput(f"--n-relevant must be a positive integer or 'auto', got {text!r}") from None
    if k < 1:
        raise InvalidInput(f"--n-relevant must be a positive integer or 'auto', got {k}")
    return k


def print_summary(s: dict) -> None:
    print(f"{s['task']}: {s['model']} (K={s['n_components']}) on {len(s['training'])} training demonstrations "
          f"{s['training']}, frames: {s['frames']}")
    for index, why in s.get("dropped_inconsistent", {}).items():
        print(f"left out demonstration {index}: its image and path disagree ({why})")
    if s.get("planar_paths"):
        print(f"2-D paths (drawn on photos): {' and '.join(s['planar_paths'])} not demonstrated; the model keeps the "
              "camera's work-plane height and an open gripper")
    if s["frames"] == "known":
        print(f"known frames: {', '.join(s['known_frames'])}")
    else:
        print(f"candidate frames {s['candidate_frames']} (matches per image {s['matches_per_image']}), "
              f"groups {s['groups']}, leads {len(s['leads'])}: {', '.join(s['leads'])}"
              + (" (incl. the hand)" if s["hand"] else "") + (", keypoints placed at their depth" if s["depth"] else ""))
    if "relevant_search" in s:
        rows = [[r["frame"], f"{r['policy']:.3f}", f"{r['cost_alone'] * 1000:.1f}"] for r in s["relevant_search"]]
        print(f"relevant-frame search ({s['relevance_method']}, on the training demonstrations): cost "
              f"{s['relevant_cost'] * 1000:.1f} mm with its choice, {s['all_frames_cost'] * 1000:.1f} mm with all "
              f"{len(s.get('leads', s.get('known_frames', [])))} frames")
        print(format_table(["frame", "score", "cost alone mm"], rows))
        if "n_relevant_costs" in s:
            print("best cost per number of relevant frames (mm): "
                  + ", ".join(f"{k + 1}: {c * 1000:.1f}" for k, c in enumerate(s["n_relevant_costs"])))
    if "frame_choice" in s:
        print("relevant frames and orientations, judged on held-out demonstrations (leave-one-out, best first):")
        rows = sorted(s["frame_choice"], key=lambda r: r["loo_cost_m"])
        print(format_table(["frames", "orientation-less", "held-out error mm"],
                           [[", ".join(r["frames"]), ", ".join(r["orientation_less"]) or "-",
                             f"{r['loo_cost_m'] * 1000:.1f}"] for r in rows]))
    elif "orientation_choice" in s and s["orientation_choice"]:
        print("orientations, judged on held-out demonstrations: " + "; ".join(
            f"{', '.join(r['orientation_less']) or 'none'} orientation-less {r['loo_cost_m'] * 1000:.1f} mm"
            for r in sorted(s["orientation_choice"], key=lambda r: r["loo_cost_m"])))
    if "orientation_less" in s and s["model"] != "ring":  # a ring model's own verdicts are its olf_flags
        print("chosen: " + ", ".join(
            f"{n} " + (f"orientation-less, anchored at ({s['anchors_m'][n][0] * 1000:.1f}, "
                       f"{s['anchors_m'][n][1] * 1000:.1f}) mm in its lead frame" if olf else "oriented")
            for n, olf in s["orientation_less"].items()))
    if s.get("obstacle_choice"):
        kept = [o for o in s["obstacle_choice"] if o["kept"]]
        print(f"obstacles, judged on held-out demonstrations ({len(s['obstacle_choice'])} other frames): " + (
            "; ".join(f"{o['frame']} kept out at {o['clearance_m'] * 1000:.0f} mm " + (
                f"like {o['like']} (beside every demonstration, and taller than the height they went round "
                f"{o['like']} at)" if o.get("like") else
                f"(held-out error {o['held_out_d_total'] * 1000:.1f} -> {o['with_keep_out'] * 1000:.1f} mm; in the "
                f"way of {sum(o['in_the_way'])} of {len(o['in_the_way'])} demonstrations)") for o in kept)
            or "none: no path kept its distance from another object"))
    if s.get("straightened"):
        numbers = [s["training"][m] for m in s["straightened"]] if "training" in s else s["straightened"]
        print(f"learnt without the detours of demonstrations {', '.join(map(str, numbers))}: the keep-outs bend "
              "the path only where an obstacle stands in the way")
    if s.get("yaw_order"):
        print(f"gripper yaw learnt, the same every {360 // s['yaw_order']} degrees (yaw order {s['yaw_order']})")
    if "olf_flags" in s:
        print("frames: " + ", ".join(f"{k} {'OLF' if v else 'OF'}{_olf_why(s.get('olf_tests', {}).get(k))}"
                                     for k, v in s["olf_flags"].items())
              + "; a ring where the thesis criteria say OLF or the turns test's held-out gain of the frame's own "
              "axes is below 0")
    print_choices(s.get("choices", {}))
    sm = s.get("smoothness")
    print("smoothness: " + ("none learnt (the paths show no motion beyond their noise); GMR's per-step means" if sm is None else
          f"noise {sm['noise_sd_m'] * 1000:.2f} mm, acceleration rate {sm['acceleration_rate_m2_s3']:.3g} m^2/s^3 "
          "(restricted likelihood over the demonstrations); the path is the most probable under it and GMR's Gaussians"))
    print(f"training d_total {s['training_d_total'] * 1000:.2f} mm (mean over the training demonstrations, x-y)")
    print(f"wrote {s['model_file']}")


NAMES = {"min_group_size": "smallest group", "n_components": "components K", "model": "model",
         "direction_estimate": "ring direction", "timing": "timing"}


def _olf_why(tests) -> str:
    """What each orientation test said of one frame: the thesis criteria (GENLFD.md 5) and the
    turns test's held-out gain of the frame's own axes (docs/rings.md; below 0 is evidence that
    the frame's rotation does not carry the path)."""
    if not tests:
        return ""
    thesis = "OLF" if tests["thesis_criteria"] else "OF"
    gain = tests["turns_gain_nats"]
    turns = "not run" if gain is None else f"{gain:+.1f} nats"
    return f" (thesis criteria {thesis}; turns test {turns})"


def print_choices(choices: dict) -> None:
    """What was chosen for each setting the user did not give, and why (the held-out errors)."""
    for key in ("min_group_size", "n_components", "model", "direction_estimate", "timing"):
        c = choices.get(key)
        if c is None:
            continue
        print(f"{NAMES[key]}: {c['value']} ({c['by']}: {c['why']})")
        rows = c.get("table") or []
        if c["by"] == "leave-one-out" and rows:
            label = {"min_group_size": "min group size", "timing": "timing"}.get(key, "model, K")
            print(format_table([label, "held-out error mm", "+- 1 s.e. mm"], [
                [str(r["min_group_size"]) if key == "min_group_size" else
                 f"{r['timing']} (choices judged {r['judged']})" if key == "timing" else
                 f"{r['model']}{' (anchored ' + ', '.join(r['anchored']) + ')' if r.get('anchored') else ''}"
                 f"{', direction ' + r['direction_estimate'] if r.get('direction_estimate', 'demonstrated') != 'demonstrated' else ''}"
                 f", {r['n_components']}",
                 "-" if r["loo_cost_m"] is None else f"{r['loo_cost_m'] * 1000:.1f}",
                 "-" if r["loo_se_m"] is None else f"{r['loo_se_m'] * 1000:.1f}"] for r in rows]))


def main(args: argparse.Namespace) -> int:
    from genlfd.pipeline import train
    from genlfd.task_model import check_output

    k = parse_n_relevant(args.n_relevant)
    check_output(args.output)  # before the work: a bad name must not cost a training run
    task_model, summary = train(args.folder, frames=args.frames, model=args.model, n_components=args.components,
                                n_relevant=k, seed=args.seed, detector=args.detector,
                                drop_inconsistent=not args.keep_inconsistent, min_group_size=args.min_group_size,
                                timing=args.timing)
    task_model.save(args.output)
    summary["model_file"] = str(args.output)
    print_summary(summary)
    if args.json:
        emit_json(summary)
    return 0
