"""What training chose, in words a technician reads: which objects the robot follows, whether their
turn matters, how well the model reproduces the demonstrations."""

from __future__ import annotations


def _mm(metres: float) -> str:
    return f"{metres * 1000:.0f} mm"


def explain_training(s: dict) -> list[str]:
    """Sentences (one per line) from a training summary (:func:`genlfd.pipeline.train`)."""
    lines = []
    n = len(s.get("training", []))
    lines.append(f"Trained on {n} demonstrations ({', '.join(str(i) for i in s.get('training', []))}).")
    for index, why in (s.get("dropped_inconsistent") or {}).items():
        lines.append(f"Demonstration {index} was left out: its image and its path disagree ({why}).")
    if s.get("frames") == "image":
        lines.append(f"It found {s.get('candidate_frames', 0)} points that appear in every image "
                     f"(candidate frames), on {s.get('groups', 0)} objects or parts of objects (groups); "
                     f"{len(s.get('leads', []))} of them were strong enough to consider.")
    olf = s.get("orientation_less") or s.get("olf_flags") or {}
    if olf:
        names = list(olf)
        lines.append(f"The robot will watch {len(names)} of them: {', '.join(names)} (marked on the images).")
        for name, less in olf.items():
            if less:
                lines.append(f"- {name}: only where it is matters, not how it is turned (orientation-less, OLF).")
            else:
                lines.append(f"- {name}: where it is and how it is turned both matter (oriented, OF).")
    if s.get("yaw_order"):
        lines.append(f"The gripper turns with the object; it looks the same every {360 // s['yaw_order']} degrees.")
    if "training_d_total" in s:
        lines.append(f"Reproducing the training demonstrations, the path is off by {_mm(s['training_d_total'])} "
                     "on average (grey: demonstrated, coloured: reproduced).")
    rows = s.get("frame_choice") or s.get("orientation_choice") or []
    if rows and all("loo_cost_m" in r for r in rows):
        best = min(rows, key=lambda r: r["loo_cost_m"])
        lines.append(f"Leaving each demonstration out in turn and predicting it from the others, the chosen frames "
                     f"miss by {_mm(best['loo_cost_m'])} (leave-one-out error; the table lists the alternatives).")
    return lines


__all__ = ["explain_training"]
