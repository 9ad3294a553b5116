"""``./buoy mission check``: a good file prints its plan, a bad one its problems, exit 1."""
import pathlib

from buoy_control.cli import check, parse_args

MISSIONS = pathlib.Path(__file__).resolve().parents[1] / 'missions'
BAD = pathlib.Path(__file__).resolve().parent / 'bad_missions'


def test_check_prints_the_plan_of_each_good_file(capsys):
    assert check([str(MISSIONS / 'tank_demo.yaml'), str(MISSIONS / 'argo_cycle.yaml')]) == 0
    out = capsys.readouterr().out
    assert "mission 'tank-demo'" in out and 'glide_climb' in out and 'park' in out


def test_check_names_the_problems_and_exits_1_if_any_file_is_bad(capsys):
    assert check([str(BAD / 'unknown_key.yaml'), str(MISSIONS / 'glide_leg.yaml')]) == 1
    captured = capsys.readouterr()
    assert 'unknown_key.yaml' in captured.err
    assert 'glide_climb' in captured.out, 'the good file is still checked and printed'


def test_abort_has_a_default_reason():
    assert parse_args(['abort']).reason == 'operator abort'
    assert parse_args(['abort', 'leak seen']).reason == 'leak seen'
