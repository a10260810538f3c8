"""Figures that read at a glance (issue 26, item 3), asserted on the matplotlib Figure objects:
every joint of a per-joint time series its own (colour, line style) and grouped by arm, the
binding cell of the slack heat map marked on the right cell with its value readable (cell
text >= 7 pt), edges on the clipping box of an unbounded set drawn unlike the limits and
named in the legend, a unit on every map axis and map statistics that say what they cover."""

from __future__ import annotations

import json
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.colors import to_rgba  # noqa: E402

from conftest import TINY_STATE, TINY_TASK  # noqa: E402


def _style(line) -> tuple:
    return to_rgba(line.get_color()), str(line.get_linestyle())


# ------------------------------------------------------------------ verify: joint torques

def test_verify_torques_give_every_joint_of_the_dual_panda_its_own_style_grouped_by_arm(dual_panda):
    from wrenchplan.report.figures_verify import _torques

    names = dual_panda.spec.actuated_joints
    assert len(names) == 14
    t = np.linspace(0.0, 1.0, 30)
    tau = np.sin(np.outer(t, np.arange(1, 15))) * dual_panda.tau_lim
    sim = SimpleNamespace(run=SimpleNamespace(t=t, tau_cmd=tau), summary=SimpleNamespace(peak_torque_utilization=0.5))
    fig = _torques(sim, dual_panda, "bilateral_I (optimized)")
    joint_lines = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_label() in names]
    assert sorted(ln.get_label() for ln in joint_lines) == sorted(names)  # each joint once
    assert len({_style(ln) for ln in joint_lines}) == len(names)  # 14 distinct (colour, line style) pairs
    # grouped by arm: one panel per arm, its legend naming exactly that arm's joints
    panels = {ax.get_title(): sorted(t.get_text() for t in ax.get_legend().get_texts()) for ax in fig.axes}
    assert sorted(panels) == ["support arm (7 joints)", "task arm (7 joints)"]
    sides = {title: {n.split("_")[0] for n in joints} for title, joints in panels.items()}
    assert all(len(s) == 1 for s in sides.values()) and len(set().union(*sides.values())) == 2  # left vs right
    # within a panel a joint reads by colour alone
    for ax in fig.axes:
        lines = [ln for ln in ax.get_lines() if ln.get_label() in names]
        assert len({to_rgba(ln.get_color()) for ln in lines}) == len(lines)
    plt.close(fig)


def test_joint_styles_stay_distinct_beyond_ten_joints_a_group():
    from wrenchplan.report.figures_verify import joint_styles

    styles = joint_styles([("one arm", range(13)), ("other", range(13, 20)), ("shared", [20])])
    assert len(styles) == 21 and len(set(styles.values())) == 21


# ------------------------------------------------------------------ per-vertex slack heat map

def _slack_case(n_v=7, seed=3):
    from wrenchplan.statics.slack_groups import kind_of

    joints = [f"j{k}" for k in range(5)]
    names = [f"tau[{j}] {side}" for j in joints for side in ("upper", "lower")]
    names += [f"f_c[{a}] {side}" for a in ("fx", "fy", "fz") for side in ("upper", "lower")]
    units = ["N m"] * 10 + ["N"] * 6
    rng = np.random.default_rng(seed)
    S = rng.uniform(5.0, 60.0, (n_v, len(names)))
    v, j = min(4, n_v - 1), names.index("f_c[fy] lower")  # the binding pair, away from the first row and column
    S[v, j] = 1.25
    binding = {"vertex": v, "constraint": names[j], "kind": "contact", "slack": S[v, j], "unit": "N"}
    scales = np.r_[np.full(10, 40.0), np.full(6, 70.0)]
    return S, names, units, [kind_of(n) for n in names], scales, binding


def test_the_binding_mark_sits_on_the_binding_cell_and_every_value_stays_readable():
    from wrenchplan.report.figures_vertices import BINDING_GID, figure_vertex_slack

    S, names, units, kinds, scales, binding = _slack_case()
    fig = figure_vertex_slack(S, names, units, kinds, scales, binding)
    heat = [ax for ax in fig.axes if ax.images]
    marks = [(ax, p) for ax in heat for p in ax.patches if p.get_gid() == BINDING_GID]
    assert len(marks) == 1
    ax, rect = marks[0]
    col = rect.get_x() + rect.get_width() / 2
    row = rect.get_y() + rect.get_height() / 2
    assert col == pytest.approx(binding["vertex"])
    labels = [t.get_text() for t in ax.get_yticklabels()]
    assert labels[int(round(row))].startswith(binding["constraint"])  # the verdict's (vertex, constraint)
    # every text in a heat map is the value of the cell it sits on: no label covers another cell
    for a in heat:
        kind_cols = [j for j, k in enumerate(kinds) if k == a.get_title().split()[0]]  # "torque constraints ..."
        assert len(a.texts) == S.shape[0] * len(kind_cols)
        for t in a.texts:
            c, r = t.get_position()
            assert t.get_text() == f"{S[int(c), kind_cols[int(r)]]:.1f}"
    at = [t for t in ax.texts if t.get_position() == (binding["vertex"], int(round(row)))]
    assert len(at) == 1 and at[0].get_text() == f"{binding['slack']:.1f}" and at[0].get_fontweight() == "bold"
    # the legend names the binding pair and its value
    legend = " ".join(t.get_text() for lg in fig.legends for t in lg.get_texts())
    assert "f_c[fy] lower" in legend and "v4" in legend and "1.25 N" in legend
    # cell text and tick labels >= 7 pt
    texts = [t for a in heat for t in a.texts] + [t for a in heat for t in a.get_yticklabels() + a.get_xticklabels()]
    assert texts and min(t.get_fontsize() for t in texts) >= 7
    plt.close(fig)


@pytest.mark.parametrize("n_v", [4, 16])
def test_the_slack_figure_grows_with_the_vertices_so_cells_hold_their_text(n_v):
    from wrenchplan.report.figures_vertices import figure_vertex_slack

    fig = figure_vertex_slack(*_slack_case(n_v))
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for ax in (a for a in fig.axes if a.images):
        box = ax.get_window_extent(renderer)
        cell_w = box.width / n_v
        cell_h = box.height / len(ax.get_yticks())
        for t in ax.texts:
            ext = t.get_window_extent(renderer)
            assert ext.width < cell_w and ext.height < cell_h, (t.get_text(), ext.width, cell_w)
    plt.close(fig)


# ------------------------------------------------------------------ clipping box vs limits

def _mixed_sets():
    """Sets built as :func:`wrench_polytopes` builds them: a wedge of two slanted torque
    limits (one real edge where they meet), unbounded elsewhere, then the clip box
    ``[-50, 50]^3`` appended last."""
    from wrenchplan.statics.polytope import box_halfspaces, polytope_from_halfspaces, polytope_from_vertices

    Ab, bb = box_halfspaces(-50.0 * np.ones(3), 50.0 * np.ones(3))
    At = np.array([[1.0, 0.3, 0.2], [-0.2, 1.0, 0.3]])
    At /= np.linalg.norm(At, axis=1)[:, None]
    bt = np.array([20.0, 20.0])
    torque = polytope_from_halfspaces(np.vstack([At, Ab]), np.r_[bt, bb], "W_e_tau")
    feasible = polytope_from_halfspaces(np.vstack([At, Ab]), np.r_[bt, bb], "W_e")
    desired = polytope_from_vertices(np.array([[0, 0, 0], [5, 0, 0], [0, 5, 0], [0, 0, 5.0]]) - 1.0, "W_e_d")
    return {"W_e_d": desired, "W_e_tau": torque, "W_e": feasible}


def _edge_collections(fig):
    from matplotlib.collections import LineCollection

    from wrenchplan.report.polytope_draw import CLIP_GID

    cols = [c for ax in fig.axes for c in ax.collections if isinstance(c, LineCollection)]
    return [c for c in cols if c.get_gid() == CLIP_GID], [c for c in cols if c.get_gid() != CLIP_GID]


def _legend_labels(fig):
    return [t.get_text() for lg in fig.legends for t in lg.get_texts()]


def test_clipping_edges_are_drawn_unlike_the_limits_and_named_in_the_legend():
    from matplotlib.patches import Polygon

    from wrenchplan.report.figures_polytopes import figure_polytopes_3d, figure_sections
    from wrenchplan.report.polytope_draw import CLIP_COLOUR, CLIP_LABEL, colour

    sets = _mixed_sets()
    red = colour("W_e", 1.0)
    fig = figure_sections(sets, [("$f_e^*$", np.zeros(3))], "t")
    clip, limits = _edge_collections(fig)
    assert clip and all(np.allclose(c.get_edgecolor()[0], CLIP_COLOUR) for c in clip)
    assert {c.get_linestyle()[0][1] is not None for c in clip} == {True}  # dashed
    limit_colours = [tuple(c.get_edgecolor()[0]) for c in limits] + [
        p.get_edgecolor() for ax in fig.axes for p in ax.patches if isinstance(p, Polygon) and not p.get_fill()]
    assert any(np.allclose(col, red) for col in limit_colours)  # W_e's slanted limit edges: red
    assert not any(np.allclose(col, CLIP_COLOUR) for col in limit_colours)
    # a clipping edge lies on the box, a limit edge does not
    for c in clip:
        seg = np.concatenate(c.get_segments())
        assert np.all(np.isclose(np.abs(seg), 50.0).any(axis=1))
    assert CLIP_LABEL in _legend_labels(fig) and "not a limit" in CLIP_LABEL
    plt.close(fig)
    fig = figure_polytopes_3d({k: v for k, v in sets.items()}, np.zeros(3), "t")
    clip, limits = _edge_collections(fig)
    assert clip and all(np.allclose(c.get_edgecolor()[0], CLIP_COLOUR) for c in clip)
    assert any(np.allclose(c.get_edgecolor()[0], red) for c in limits)
    assert CLIP_LABEL in _legend_labels(fig)
    plt.close(fig)


def test_a_bounded_set_draws_no_clipping_edge_and_no_legend_entry():
    from wrenchplan.report.figures_polytopes import figure_sections
    from wrenchplan.report.polytope_draw import CLIP_LABEL
    from wrenchplan.statics.polytope import box_halfspaces, polytope_from_halfspaces

    sets = _mixed_sets()
    Ab, bb = box_halfspaces(-500.0 * np.ones(3), 500.0 * np.ones(3))  # far outside: no face on it
    A = np.vstack([np.eye(3) + 0.1, -np.eye(3) + 0.1, Ab])
    sets["W_e"] = polytope_from_halfspaces(A, np.r_[np.full(6, 30.0), bb], "W_e")
    sets.pop("W_e_tau")
    fig = figure_sections(sets, [("$f_e^*$", np.zeros(3))], "t")
    assert not _edge_collections(fig)[0] and CLIP_LABEL not in _legend_labels(fig)
    plt.close(fig)


def test_the_clip_box_found_in_a_real_check_is_the_one_it_was_clipped_to(tmp_path):
    """The drawing finds the clip box as the sets' last 2d halfspaces: true of the sets a
    check builds (and of their 2D sections)."""
    from wrenchplan.api.library import check_files
    from wrenchplan.report.polytope_draw import clip_rows, sections_at
    from wrenchplan.report.polytope_section import sets_of

    state = tmp_path / "state.json"
    state.write_text(json.dumps(TINY_STATE))
    pc = check_files(TINY_TASK, state)
    p = pc.polytopes
    for poly in (p.torque, p.contact, p.feasible):
        A, b = clip_rows(poly)
        assert len(A) == 6
        np.testing.assert_allclose(b, np.r_[p.clip_upper, -p.clip_lower])
    slices = sections_at(sets_of(pc), pc.task.wrench_set.nominal, (0, 1))
    assert slices["W_e"].clip.any() and not slices["W_e_d"].clip.any()


# ------------------------------------------------------------------ maps

@pytest.mark.parametrize("key, unit", [("task.position.y", "m"), ("support.point.x", "m"), ("contact.mu", "-"),
                                       ("contact.alpha", "N"), ("margins.torque", "N m"), ("margins.contact", "N"),
                                       ("margins.clearance", "m"), ("wrench_set.scale", "-"),
                                       ("wrench_set.deltas.1.0", "N"), ("wrench_set.nominal.4", "N m"),
                                       ("wrench_set.nominal.x", "N"), ("task.orientation.rpy.1", "rad"),
                                       ("environment.0.center.z", "m"), ("solver.weights.posture", "-")])
def test_map_key_units(key, unit):
    from wrenchplan.map.figures import key_unit

    assert key_unit(key) == unit


def _map_folder(tmp_path, axes):
    from wrenchplan.map.dataset import build_dataset, write_netcdf
    from wrenchplan.map.grid import Axis, Grid

    grid = Grid(tuple(Axis(k, tuple(v)) for k, v in axes))
    records = {}
    for i in grid.points():
        if i % 3 == 2:
            records[i] = {"status": "unreachable", "message": "cannot reach"}
        else:
            slack = 2.0 - i
            records[i] = {"status": "feasible" if slack >= 0 else "infeasible", "min_slack": slack,
                          "slack_unit": "N", "binding_constraint": "f_c[fx] lower", "binding_kind": "contact",
                          "solve_time": 0.5 + 0.1 * i, "wall_time": 0.6 + 0.1 * i, "binding_vertex": 0}
    ds = build_dataset(grid, records, ["j"], ["j"], 3, {"title": "t", "task_file": "t.yaml"})
    folder = tmp_path / "map"
    folder.mkdir()
    write_netcdf(ds, folder / "map.nc")
    return folder, ds, records


def test_every_map_axis_has_a_unit(tmp_path):
    import re

    from wrenchplan.map.figures import figure_map_1d, figure_map_2d

    _, ds, _ = _map_folder(tmp_path, [("task.position.y", [-0.1, 0.0, 0.1]), ("contact.mu", [0.2, 0.4])])
    fig = figure_map_2d(ds)
    data_axes = [ax for ax in fig.axes if ax.get_title()]
    assert len(data_axes) == 2
    for ax in data_axes:
        assert ax.get_xlabel() == "task.position.y [m]" and ax.get_ylabel() == "contact.mu [-]"
    plt.close(fig)
    (tmp_path / "b").mkdir()
    _, ds, _ = _map_folder(tmp_path / "b", [("margins.torque", [0.5, 1.0, 1.5, 2.0])])
    fig = figure_map_1d(ds)
    assert all(re.search(r"\[.+\]$", ax.get_xlabel()) for ax in fig.axes if ax.get_xlabel())
    assert fig.axes[-1].get_xlabel() == "margins.torque [N m]" and "[N]" in fig.axes[0].get_ylabel()
    plt.close(fig)


def test_map_statistics_say_which_points_they_cover(tmp_path):
    from wrenchplan.report import Table
    from wrenchplan.report.map_section import map_blocks

    folder, _, records = _map_folder(tmp_path, [("task.position.y", [-0.1, 0.0, 0.1]), ("contact.mu", [0.2, 0.4])])
    rows = {r[0]: r[1] for b in map_blocks(folder) if isinstance(b, Table) and b.key == "map_counts" for r in b.rows}
    solved = sum(1 for r in records.values() if "solve_time" in r)
    unreachable = len(records) - solved
    assert solved == 4 and unreachable == 2
    times = [r["solve_time"] for r in records.values() if "solve_time" in r]
    assert rows["solve time per point"] == (f"median {np.median(times):.2f} s, max {max(times):.2f} s over the "
                                            f"{solved} solved points; {unreachable} unreachable points have no "
                                            "solve time")
    assert rows["min slack range"].endswith(f"over the {solved} solved points; {unreachable} unreachable points "
                                            "have no min slack")
