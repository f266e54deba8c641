"""Fuzz the `roboassist` verbs with bad input: flags, values, paths, config files, damaged datasets.

Run: ``.venv/bin/python bench/fuzz_cli.py --cases=100 --seed=0`` (``--cases=500`` for the full run,
about five times as long). Every case is one bad thing on an otherwise valid command line, so the
command must refuse it. Counted per case:

* ``traceback``: an exception escaped the CLI (in-process) or "Traceback" on stderr (subprocess);
* ``exit_0``: the bad input was accepted (exit status 0), ``timeout``: it ran past ``--timeout_s``;
* ``not_one_line``: the refusal took other than one line on stderr;
* ``lost``: a file of a dataset the command was pointed at changed or disappeared;
* ``survivors``: a process the command started outlived it.

Cases run in-process through ``roboassist_vla.cli.main`` (imports paid once, cheap), every
``--subprocess_every``-th through a real ``python -m roboassist_vla.cli`` (the real exit path; its
processes are tagged through an environment variable so survivors are found), and ``--kill_cases``
recordings are killed with SIGKILL at a random moment. The same seed gives the same cases.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import draccus
import psutil

from roboassist_vla.cli import main as cli_main
from roboassist_vla.data.manifest import MANIFEST
from roboassist_vla.data.verify import verify_dataset

REPO = "roboassist/grasp_bottle"
TINY = [
    "--width=32",
    "--height=32",
    "--cameras=[head]",
    "--max_steps=4",
    "--keep_failures=true",
    "--progress=false",
]
TAG = "ROBOASSIST_FUZZ_CASE"


@dataclass
class FuzzConfig:
    # number of bad-input cases (the kill cases come on top)
    cases: int = 100
    seed: int = 0
    # recordings killed with SIGKILL at a random moment (each simulates a few seconds)
    kill_cases: int = 2
    # run every n-th case as a real subprocess (0: none)
    subprocess_every: int = 10
    # a case running longer than this accepted its bad input
    timeout_s: float = 60.0
    # scratch folder (default: a temporary one, removed at the end)
    workdir: Path | None = None
    # write the per-case results here (JSON lines)
    results: Path | None = None


class CaseTimeout(BaseException):
    """Raised by the alarm in the middle of a case: not an Exception, so no handler swallows it."""


@dataclass
class Case:
    kind: str
    argv: list[str]
    dataset: Path | None = None  # a dataset the command is pointed at; it must not change


def _digests(root: Path | None) -> dict[str, str]:
    if root is None or not root.exists():
        return {}
    return {p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}  # fmt: skip


GARBAGE = ["abc", "[1,", "{}", "1.5.2", "--", "[[]]", "é", "0x", "none_of_these"]
# verb words -> (valid base flags, {flag: known-bad values}); {s} is the case's scratch folder.
VERBS: dict[str, tuple[list[str], dict[str, list[str]]]] = {
    "record": (["--object=bottle", "--root={s}/rec", "--episodes=1", *TINY], {
        "episodes": ["0", "-3"], "fps": ["0", "501", "-1"], "width": ["0", "31", "-32"], "height": ["16"],
        "max_steps": ["0", "-1"], "cameras": ["[]", "[nose]", "[head,ear]"], "skill": ["fly", ""],
        "object": ["scalpel", "bottle2"], "source": ["magic", ""], "resume": ["maybe", "2"],
        "seed": GARBAGE[:3], "root": ["", "/proc/nope", "/dev/null/x", "{s}/afile"],
    }),
    "build-corpus": (["--recipe={s}/recipe.yaml", "--root={s}/corpus", "--progress=false"], {
        "recipe": ["", "/no/such.yaml", "{s}", "{s}/garbage.yaml"], "root": ["", "/proc/nope", "{s}/afile"],
        "skills": ["[fly]", "[]"], "resume": ["maybe"],
    }),
    "deploy": (["--base=kinematic", "--max_sim_s=0.5", "--rerun.enabled=false", "--output_dir={s}/deploy"], {
        "method": ["nope", ""], "base": ["flying"], "seed": ["x", "1.5"], "procedure": ["surgery9"],
        "objects": ["[teapot]"], "skills.source": ["nope"], "output_dir": ["", "/proc/nope", "{s}/afile"],
    }),
    "eval": (["--suite=experts", "--checkpoints={s}/none", "--episodes=1", "--output_dir={s}/eval"], {
        "suite": ["nope", ""], "episodes": ["0", "-2", "x"], "experts": ["[grasp_teapot]", "[]x"],
        "checkpoints": ["", "/proc/nope", "{s}/afile"], "output_dir": ["", "/proc/nope", "{s}/afile"],
    }),
    "dataset summary": (["--root={d}"], {"root": ["", "/proc/nope", "{s}/afile", "{s}/empty"]}),
    "dataset verify": (["--root={d}"], {"root": ["", "/no/such", "{s}/afile", "{s}/empty"]}),
    "dataset viz": (["--root={d}", f"--repo_id={REPO}", "--output={s}/x.rrd"], {
        "episode": ["-1", "99", "abc"], "repo_id": ["roboassist/none", "", "../.."],
        "output": ["", "/proc/nope/x.rrd", "{s}"], "root": ["", "/proc/nope"],
    }),
    "viz dataset": (["--root={d}", f"--repo_id={REPO}", "--output={s}/x.rrd"], {
        "episode": ["-2", "1000"], "output": ["/proc/nope/y.rrd"], "root": ["/no/such"],
    }),
    "plan-bench": (["--episodes=2", "--scenario=single_object", "--workers=1", "--same_state_samples=0",
                    "--output_dir={s}/pb", "--progress=false"], {
        "episodes": ["0", "-1"], "workers": ["0", "17"], "anticipation_stages": ["-1"],
        "same_state_samples": ["-1"], "scenario": ["everything", ""], "backend.type": ["oracle"],
        "output_dir": ["", "/proc/nope", "{s}/afile"],
    }),
    "views": (["--task=grasp_bottle", "--width=32", "--height=32", "--output_dir={s}/views"], {
        "task": ["grasp_scalpel", ""], "output_dir": ["", "/proc/nope", "{s}/afile"], "cameras": ["[nose]"],
    }),
    "info": ([], {"hand": ["hook", ""]}),
    "train-monitor": (["--dataset.output_dir={s}/frames", "--output={s}/w.pt"], {
        "output": ["", "/proc/nope/w.pt", "{s}"], "dataset.output_dir": ["", "/proc/nope"],
    }),
    "assets": ([], {}),
    "demo": (["--output_dir={s}/demo"], {"output_dir": ["", "/proc/nope"]}),
}  # fmt: skip
TYPED = {
    "record": ["episodes", "fps", "width", "seed", "keep_failures"], "plan-bench": ["episodes", "workers"],
    "views": ["width", "seed"], "assets": ["max_faces", "force"], "dataset viz": ["episode"],
    "demo": ["render.width", "robot.fixed_base"], "train-monitor": ["train.epochs", "regenerate"],
}  # fmt: skip


def _corrupt(rng: random.Random, root: Path) -> str:
    """Damage one file of the dataset at ``root`` for sure (the bytes differ afterwards)."""
    files = sorted(p for p in root.rglob("*") if p.is_file())
    path = rng.choice(files)
    data = path.read_bytes()
    hows = ["truncate", "flip", "random", "delete", "append"] if data else ["delete", "append"]
    if path.name == MANIFEST.name:  # without a manifest a dataset is one recorded before checksums: valid
        hows.remove("delete")
    how = rng.choice(hows)
    if how == "truncate":
        path.write_bytes(data[: rng.randrange(len(data))])
    elif how == "flip":  # XOR with a non-zero byte changes every byte of the span
        start = rng.randrange(len(data))
        span = bytes(b ^ rng.randrange(1, 256) for b in data[start : start + rng.randint(1, 200)])
        path.write_bytes(data[:start] + span + data[start + len(span) :])
    elif how == "random":
        path.write_bytes(os.urandom(rng.randint(1, 2 * len(data))))
    elif how == "delete":
        path.unlink()
    else:
        path.write_bytes(data + os.urandom(rng.randint(1, 64)))
    return f"{how} {path.relative_to(root)}"


def make_case(rng: random.Random, index: int, scratch: Path, sound: Path) -> Case:
    kind = rng.choices(["unknown_flag", "garbage_type", "bad_value", "config_file", "damaged_dataset"],
                       weights=[1, 2, 4, 1, 3])[0]  # fmt: skip
    case_dir = scratch / f"case{index:04d}"
    case_dir.mkdir()
    (case_dir / "afile").write_text("not a folder\n")
    (case_dir / "empty").mkdir()
    (case_dir / "garbage.yaml").write_bytes(b"datasets: [\x00\xff:")
    shutil.copy(scratch / "recipe.yaml", case_dir / "recipe.yaml")
    dataset_base = case_dir / "ds"
    shutil.copytree(sound, dataset_base / REPO)
    if kind == "damaged_dataset":
        what = _corrupt(rng, dataset_base / REPO)
        verb = rng.choice(["dataset summary", "dataset verify", "dataset viz", "viz dataset", "record"])
        flags = VERBS[verb][0]
        if verb == "record":
            flags = ["--object=bottle", f"--root={dataset_base}", "--episodes=3", "--resume=true", *TINY]
        return Case(
            f"{kind}: {what}", [*verb.split(), *_fill(flags, case_dir, dataset_base)], dataset_base / REPO
        )
    verb = rng.choice([v for v in VERBS if kind != "bad_value" or VERBS[v][1]])
    base, bad_values = VERBS[verb]
    flags = _fill(base, case_dir, dataset_base)
    if verb == "record" and rng.random() < 0.5:  # aimed at a sound dataset, resuming: it must not change
        flags = [f for f in flags if not f.startswith("--root=")] + [
            f"--root={dataset_base}",
            "--resume=true",
        ]
    if kind == "unknown_flag":
        bad = f"--{rng.choice(['zz', 'rooot', 'episode.s', 'x'])}{rng.randrange(100)}={rng.choice(GARBAGE)}"
    elif kind == "garbage_type" and verb in TYPED:
        bad = f"--{rng.choice(TYPED[verb])}={rng.choice(GARBAGE)}"
    elif kind == "garbage_type":  # a verb without typed flags here: a stray positional word
        bad = rng.choice(GARBAGE[:3])
    elif kind == "config_file":
        content = rng.choice([None, "a: [1\n", "- 1\n- 2\n", "\x00\x01binary", "42\n"])
        path = case_dir / f"config{rng.randrange(1000)}.yaml"
        if content is not None:
            path.write_text(content)
        bad = f"--config_path={path}"
    elif bad_values:
        name = rng.choice(sorted(bad_values))
        value = _fill([rng.choice(bad_values[name])], case_dir, dataset_base)[0]
        flags = [f for f in flags if not f.startswith(f"--{name}=")]
        bad = f"--{name}={value}"
    else:
        bad = f"--{rng.choice(GARBAGE)}"
    touched = dataset_base / REPO if any(str(dataset_base) in f for f in flags) else None
    return Case(kind, [*verb.split(), *flags, bad], touched)


def _fill(flags: list[str], scratch: Path, dataset_base: Path) -> list[str]:
    return [f.replace("{s}", str(scratch)).replace("{d}", str(dataset_base)) for f in flags]


def _tagged(tag: str) -> list[psutil.Process]:
    found = []
    for proc in psutil.process_iter():
        with contextlib.suppress(psutil.Error):
            if proc.environ().get(TAG) == tag and proc.status() != psutil.STATUS_ZOMBIE:
                found.append(proc)
    return found


def _alarm(_signum: int, _frame: object) -> None:
    raise CaseTimeout


def run_in_process(case: Case, timeout_s: float) -> dict:
    err, out = io.StringIO(), io.StringIO()
    before = {c.pid for c in psutil.Process().children(recursive=True)}
    result: dict = {"traceback": False, "timeout": False}
    signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout_s)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            result["rc"] = cli_main(case.argv)
    except CaseTimeout:
        result.update(rc=None, timeout=True)
    except SystemExit as exit_:
        result["rc"] = exit_.code if isinstance(exit_.code, int) else 1
    except Exception as exc:  # the defect being counted: an exception escaped the CLI
        result.update(rc=None, traceback=True, exception=f"{type(exc).__name__}: {exc}"[:300])
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
    time.sleep(0.05)
    result["survivors"] = len({c.pid for c in psutil.Process().children(recursive=True)} - before)
    result["stderr"] = err.getvalue()
    return result


def run_subprocess(case: Case, timeout_s: float, tag: str) -> dict:
    env = {**os.environ, TAG: tag}
    cmd = [sys.executable, "-m", "roboassist_vla.cli", *case.argv]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s, env=env)
        result = {"rc": done.returncode, "stderr": done.stderr, "timeout": False}
    except subprocess.TimeoutExpired as expired:
        result = {"rc": None, "stderr": str(expired.stderr or ""), "timeout": True}
    time.sleep(0.3)
    survivors = _tagged(tag)
    for proc in survivors:  # leave nothing running after the fuzzer either
        with contextlib.suppress(psutil.Error):
            proc.kill()
    result.update(traceback="Traceback" in result["stderr"], survivors=len(survivors))
    return result


def kill_case(rng: random.Random, index: int, scratch: Path, sound: Path) -> dict:
    """A real recording resumed onto a copy of the sound dataset, SIGKILLed at a random moment."""
    base = scratch / f"kill{index}"
    shutil.copytree(sound, base / REPO)
    root = base / REPO
    earlier = _digests(root)
    tag = f"kill-{index}"
    cmd = [sys.executable, "-m", "roboassist_vla.cli", "record", "--object=bottle", f"--root={base}",
           "--episodes=6", "--resume=true", *TINY]  # fmt: skip
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env={**os.environ, TAG: tag}
    )
    time.sleep(rng.uniform(4.0, 14.0))
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    time.sleep(1.0)
    survivors = _tagged(tag)
    for p in survivors:
        with contextlib.suppress(psutil.Error):
            p.kill()
    after = _digests(root)
    episode_files = [f for f in earlier if f.startswith(("data/", "videos/", "meta/episodes/"))]
    lost = sum(after.get(f) != earlier[f] for f in episode_files)
    corrupt = [p.line() for p in verify_dataset(root).corrupt]
    return {"kind": "kill -9 record", "survivors": len(survivors), "lost": lost, "corrupt": corrupt,
            "rc": None, "traceback": False, "timeout": False, "stderr": "", "exit_0": False,
            "not_one_line": False}  # fmt: skip


def record_sound_dataset(scratch: Path) -> Path:
    base = scratch / "sound"
    argv = ["record", "--object=bottle", f"--root={base}", "--episodes=2", *TINY]
    with contextlib.redirect_stdout(io.StringIO()):
        if cli_main(argv) != 0:
            raise SystemExit("fuzz_cli: could not record the sound dataset")
    (scratch / "recipe.yaml").write_text(json.dumps({
        "description": "fuzz",
        "defaults": {"source": "scripted", "width": 32, "height": 32, "cameras": ["head"], "max_steps": 4,
                     "keep_failures": True},
        "datasets": [{"skill": "grasp", "object": "bottle", "episodes": 1, "seed": 0}],
    }))  # fmt: skip
    return base / REPO


def main() -> int:
    cfg = draccus.parse(FuzzConfig)
    scratch = Path(cfg.workdir or tempfile.mkdtemp(prefix="roboassist-fuzz-"))
    scratch.mkdir(parents=True, exist_ok=True)
    rng = random.Random(cfg.seed)
    start = time.perf_counter()
    sound = record_sound_dataset(scratch)
    totals: Counter[str] = Counter()
    results = []
    for i in range(cfg.cases):
        case = make_case(rng, i, scratch, sound)
        before = _digests(case.dataset)
        sub = cfg.subprocess_every and i % cfg.subprocess_every == 0
        t0 = time.perf_counter()
        r = run_subprocess(case, cfg.timeout_s, f"case-{i}") if sub else run_in_process(case, cfg.timeout_s)
        after = _digests(case.dataset)
        lines = [line for line in r["stderr"].strip().splitlines() if line.strip()]
        # A damaged dataset may be reported one line per problem; each must be a clean error line.
        damaged = case.kind.startswith("damaged")
        one_line = len(lines) == 1 or (damaged and all(": error: " in x for x in lines))
        lost = len(set(before) - set(after)) + sum(after.get(k) != v for k, v in before.items() if k in after)
        r.update(case=i, kind=case.kind, argv=case.argv, subprocess=bool(sub), lost=lost,
                 seconds=round(time.perf_counter() - t0, 2), exit_0=r["rc"] == 0,
                 not_one_line=r["rc"] not in (0, None) and not one_line)  # fmt: skip
        for key in ("traceback", "exit_0", "timeout", "not_one_line", "lost", "survivors"):
            totals[key] += int(r[key])
        totals[r["kind"].split(":")[0]] += 1
        results.append(r)
        shutil.rmtree(scratch / f"case{i:04d}", ignore_errors=True)
    for k in range(cfg.kill_cases):
        r = kill_case(rng, k, scratch, sound)
        totals["survivors"] += r["survivors"]
        totals["lost"] += r["lost"]
        totals["kill_corrupt"] += bool(r["corrupt"])
        results.append(r)
    if cfg.results is not None:
        cfg.results.write_text("".join(json.dumps(r, default=str) + "\n" for r in results))
    bad = [r for r in results if r["traceback"] or r["exit_0"] or r["timeout"] or r["not_one_line"]
           or r["lost"] or r["survivors"] or r.get("corrupt")]  # fmt: skip
    for r in bad[:20]:
        print(f"  case {r.get('case', '-')} [{r['kind']}] rc={r['rc']} {' '.join(r.get('argv', []))}\n"
              f"    {r.get('exception') or r['stderr'].strip()[-300:] or r.get('corrupt')}")  # fmt: skip
    kinds = ", ".join(f"{k} {n}" for k, n in sorted(totals.items()) if k not in _METRICS)
    print(
        f"fuzz_cli seed={cfg.seed}: {cfg.cases} cases + {cfg.kill_cases} kills in "
        f"{time.perf_counter() - start:.0f} s ({kinds})"
    )
    print("  " + ", ".join(f"{k} {totals[k]}" for k in _METRICS))
    if cfg.workdir is None:
        shutil.rmtree(scratch, ignore_errors=True)
    return 1 if bad else 0


_METRICS = ("traceback", "exit_0", "timeout", "not_one_line", "lost", "survivors", "kill_corrupt")

if __name__ == "__main__":
    sys.exit(main())
