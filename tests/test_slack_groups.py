"""Constraint groups (:mod:`wrenchplan.statics.slack_groups`): one kind in one unit each, a 6-row grip
split into force and moment, the same minima from a slack matrix and from named rows."""

from __future__ import annotations

import numpy as np

from wrenchplan.statics.slack_groups import group_columns, group_key, kind_of, min_by_group, min_over_rows, split_key

NAMES = ["tau[j1]", "tau[j2]", "f_c[x]", "f_c[y]", "f_c[z]", "m_c[x]", "m_c[y]", "m_c[z]"]
KINDS = [kind_of(n) for n in NAMES]
UNITS = ["N m", "N m", "N", "N", "N", "N m", "N m", "N m"]
S = np.array([[3.0, 1.0, 7.0, 5.0, 6.0, 0.4, 0.9, 0.8],
              [2.0, 4.0, 8.0, 9.0, 0.5, 0.7, 0.3, 0.6]])


def test_groups_by_hand():
    assert KINDS == ["torque"] * 2 + ["contact"] * 6
    assert group_columns(KINDS, UNITS) == [("torque", "torque", "N m", [0, 1]),
                                           ("contact", "contact force", "N", [2, 3, 4]),
                                           ("contact", "contact moment", "N m", [5, 6, 7])]
    assert min_by_group(S, KINDS, UNITS) == {"torque [N m]": 1.0, "contact force [N]": 0.5,
                                             "contact moment [N m]": 0.3}
    # a 3-row contact in one unit keeps the plain label
    assert min_by_group(S[:, :5], KINDS[:5], UNITS[:5]) == {"torque [N m]": 1.0, "contact [N]": 0.5}


def test_named_rows_give_the_same_minima():
    rows = [dict(zip(NAMES, r)) for r in S] + [{"tau[j1]": None, "unknown": -9.0}]
    got = min_over_rows(rows, dict(zip(NAMES, UNITS)))
    expected = min_by_group(S, KINDS, UNITS)
    assert [group_key(label, unit) for label, _, unit in got] == list(expected)  # the same order
    assert {group_key(label, unit): v for label, v, unit in got} == expected


def test_keys_round_trip():
    assert split_key(group_key("contact moment", "N m")) == ("contact moment", "N m")
    assert split_key("torque") == ("torque", "")
