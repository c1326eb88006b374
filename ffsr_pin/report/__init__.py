"""``ffsr report``: one self-contained HTML page per study (study.py computes, sections.py and page.py render;
capture.py computes and renders the capture section of a configuration with a target)."""

from ffsr_pin.report.page import Section, render_page
from ffsr_pin.report.study import Study, run_study

__all__ = ["Section", "Study", "render_page", "run_study", "report_html"]


def report_html(study: Study, command: str) -> str:
    """The whole report page of a study."""
    from ffsr_pin.report.sections import study_sections

    name = study.config_path.name
    kind = "planar" if study.planar else "spatial"
    subtitle = [
        f"{name}: {study.robot_info['source']} ({kind}, {study.robot_info['dof']} joints), "
        f"measure '{study.plan_json['measure']}', margin S0 = {study.plan_json['margin']:g}",
        "Which initial attitudes of the base let the end-effector follow this path without meeting a dynamic singularity?",
    ]
    if study.capture is not None:
        subtitle.append(
            f"When can the arm grasp the target '{study.problem.config.target.name}' without meeting one, and what "
            "does the stack do after?"
        )
    return render_page(f"ffsr report: {name}", study_sections(study, command), subtitle)
