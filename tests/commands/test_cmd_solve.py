"""`vkc-up solve` on PDDL files a user brings."""

import json

from vkc_up.cli import main
from vkc_up.domains.export_samples import PDDL_DIR


def test_solve_exported_sample(capsys):
    d = PDDL_DIR / "conventional" / "arena"
    code = main(["solve", str(d / "domain.pddl"), str(d / "problem.pddl"), "--planner", "fd:lazy-gbfs-ff",
                 "--json"])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "solved" and data["domain"] == "arena-conventional-domain"
    assert data["stats"]["time_build_s"] > 0  # reading and checking the files


def test_hand_written_pddl(tmp_path, capsys):
    (tmp_path / "d.pddl").write_text(
        "(define (domain lights) (:requirements :strips :typing) (:types lamp)\n"
        " (:predicates (on ?l - lamp))\n"
        " (:action switch-on :parameters (?l - lamp) :precondition (not (on ?l)) :effect (on ?l)))\n")
    (tmp_path / "p.pddl").write_text(
        "(define (problem two) (:domain lights) (:objects a b - lamp) (:init) (:goal (and (on a) (on b))))\n")
    code = main(["solve", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")])
    out = capsys.readouterr().out
    assert code == 0 and "(switch-on a)" in out and "(switch-on b)" in out


def test_unsolvable_pddl(tmp_path, capsys):
    (tmp_path / "d.pddl").write_text(
        "(define (domain stuck) (:predicates (p) (q))\n"
        " (:action a :parameters () :precondition (p) :effect (q)))\n")
    (tmp_path / "p.pddl").write_text("(define (problem s) (:domain stuck) (:init) (:goal (q)))\n")
    code = main(["solve", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"), "--json"])
    assert code == 1 and json.loads(capsys.readouterr().out)["status"] == "unsolvable"


def test_pddl_that_does_not_parse(tmp_path, capsys):
    good = PDDL_DIR / "vkc" / "drawer"
    (tmp_path / "bad.pddl").write_text("(define (domain x)\n (:predicates (p)\n (:action a :parameters ()")
    code = main(["solve", str(tmp_path / "bad.pddl"), str(good / "problem.pddl")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1
    assert "bad.pddl:3: unbalanced parentheses" in err
    (tmp_path / "badp.pddl").write_text("(define (problem q) (:domain drawer-vkc-domain) (:init (nosuch)))")
    code = main(["solve", str(good / "domain.pddl"), str(tmp_path / "badp.pddl")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "badp.pddl:1: expected (:goal CONDITION)" in err


def test_missing_file(tmp_path, capsys):
    code = main(["solve", str(tmp_path / "none.pddl"), str(tmp_path / "p.pddl")])
    assert code == 2 and "no such domain file" in capsys.readouterr().err


def test_features_fast_downward_lacks_are_named(tmp_path, capsys):
    (tmp_path / "d.pddl").write_text(
        "(define (domain num) (:requirements :strips :numeric-fluents) (:predicates (done))\n"
        " (:functions (fuel))\n"
        " (:action go :parameters () :precondition (> (fuel) 0) :effect (and (done) (decrease (fuel) 1))))\n")
    (tmp_path / "p.pddl").write_text("(define (problem n) (:domain num) (:init (= (fuel) 2)) (:goal (done)))\n")
    for planner in ("fd", "bfws"):
        code = main(["solve", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"), "--planner", planner])
        err = capsys.readouterr().err.strip()
        assert code == 2 and len(err.splitlines()) == 1
        assert "d.pddl:1: numeric fluents (:numeric-fluents) are not supported" in err
    # without the requirement, the construct is named with its line
    text = (tmp_path / "d.pddl").read_text().replace(" :numeric-fluents", "")
    (tmp_path / "d.pddl").write_text(text)
    code = main(["solve", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "d.pddl:3: numeric fluents are not supported: (> (fuel) 0) in action 'go'" in err
