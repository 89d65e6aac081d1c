#!/usr/bin/env python3
"""Compares two directories recorded by `scripts/same_answers.sh record`.

Every number in the JSON and CSV outputs and every line of the rendered
verification report must be identical, except
- wall-clock timings (keys and columns named in TIMING), which vary run to
  run on a shared machine;
- the lines of the report that name the rendering commit, date and machine,
  and the time the latch sensitivity study took (VOLATILE_LINE);
- the differences listed in KNOWN, each with the defect whose fix explains it,
  and the deliberate prose changes of the report listed in KNOWN_MD.
SVG plots are not compared (issue 15 changes their legends on purpose).
A file recorded as NAME.sha256 (the 17 MB latch history) is compared by
its SHA-256.
Exit status 0 when the two directories agree, 1 otherwise (the differences
are printed).
"""
import csv
import hashlib
import json
import re
import sys
from pathlib import Path

# Keys whose values are wall-clock or machine facts, not answers.
TIMING_KEYS = {"timings_s", "solve_s", "time_s", "sweep", "peak_rss_bytes"}
VOLATILE_LINE = re.compile(
    r"(Rendered|rendered|commit|Commit|machine|Machine|Generated|generated|threshold searches and \d+ runs in)"
)
# (path glob, key path or line pattern, reason): differences explained by a fixed defect.
# A key of None waives the whole file.
KNOWN = [
    # Issue 15: a value that was not computed is absent, never 0.0.
    ("run/cantilever*/result.json", "contact", "elasticity scenes have no contact block"),
    # Issue 15, item 4: segment-based mortar integration against master
    # surfaces (the unsegmented rule integrated across master-face edges).
    # Measured at 5 mN: deflection -2.4e-4 (pair_quarter), -4.2e-4 (pair),
    # peak pressure -1.8% / -0.8% (pair_quarter's now within 6e-4 of the
    # rigid-plane scene's, as Hertz has it); fig9 deflections -2.2e-4 to
    # -3.8e-4, half-widths unchanged. Rigid-plane scenes are identical.
    ("run/pair*/result.json", None, "segment-based mortar integration"),
    ("fig9/fig9.json", None, "segment-based mortar integration"),
    ("fig9/fig9.csv", None, "segment-based mortar integration"),
]
# (path glob, regex on a line of A, regex on a line of B, reason): deliberate
# changes of the report's prose (issue 15: a hard-coded number replaced by the
# run's, a fixed defect). Both sides have the matched text replaced by a
# placeholder before the comparison, so the rest of the line must still agree.
NUM = r"[0-9.]+(?:e-?[0-9]+)?"
KNOWN_MD = [
    # Issue 15, item 4: the hard-case figures re-measured after the
    # segment-based mortar integration (tests/hard_cases.rs asserts them).
    ("verification.md",
     r"converges in 4-5 iterations",
     r"converges in 3-5 iterations",
     "hard cases, segment-based mortar: the fewest penalty iterations 4 -> 3"),
    ("verification.md",
     r"within 2\.3-6\.5% of Johnson's",
     r"within 2\.1-6\.4% of Johnson's",
     "hard cases, segment-based mortar: the 10 uN-100 mN Johnson range"),
    ("verification.md",
     r"deflection changed by 3e-7 relative",
     r"deflection changed by 2\.4e-7 relative",
     "hard cases, segment-based mortar: the sliver's change"),
    ("verification.md",
     r"it is 1\.5% softer",
     r"it is 0\.30% softer",
     "hard cases, segment-based mortar: the coarse slave's offset (segmentation removed most of it)"),
    ("verification.md",
     r"the default plateau leaves under three elements per half-width there",
     r"the default plateau leaves [0-9.]+ elements per half-width there",
     "summary: the elements per half-width are computed (2.8, §1b's figure)"),
    ("verification.md",
     r"at a third to a half of the time;",
     rf"at {NUM}(?:-{NUM})? of its time on the same TET10 meshes;",
     "summary: plane-quarter's time ratio is measured (0.41-0.58, not 'a third to a half')"),
    ("verification.md",
     r"at several times the time and memory;",
     rf"at {NUM}(?:-{NUM})?x the time and {NUM}(?:-{NUM})?x the memory;",
     "summary: the pair's time and memory ratios are the §3 table's"),
    ("verification.md",
     r"\(errors of 100s of %\)",
     rf"\(errors of {NUM}(?:-{NUM})?%\)",
     "summary: the uniform meshes' errors are the §3 table's"),
    ("verification.md",
     r"the same average is below 1e-15 m\.",
     rf"the same average is {NUM} m\.",
     "§4, defect: h_c²/(6r) at h_c = 7 nm, r = 40 µm is 2.0e-13 m, not below 1e-15 m"),
    ("verification.md",
     r"differ from it by 4\.6-9% and k_c \(8\.6%\)",
     rf"differ from it by {NUM}-{NUM}% and k_c \({NUM}%\)",
     "check reason: stale figures replaced by the run's (Johnson 4.8%, Eq. (3) 9.1%, F/k_c 8.5% at 5 mN)"),
    ("verification.md",
     r"well below the 8-9% the laws differ by",
     rf"well below the {NUM}-{NUM}% Eq\. \(3\) differs by",
     "check reason: Eq. (3)'s measured span over 0.1-10 mN (6.7-9.1%)"),
    ("verification.md",
     r"off by more than the 8-9% that separates",
     rf"off by more than the {NUM}-{NUM}% that separates",
     "check reason: Eq. (3)'s measured span over 0.1-10 mN (6.7-9.1%)"),
    ("verification.md",
     r"^\| solves\.(force_balance|residual) \| pass \| [0-9.e-]+ \|",
     r"^\| solves\.(force_balance|residual) \| pass \| [0-9.e-]+ \|",
     "defect: the two solve checks covered only §1, §1b and the tiered meshes; they cover every solve"),
    ("verification.md",
     r"is comparable with δ = 3 pm\.",
     rf"is comparable with Johnson's δ = {NUM} pm\.",
     "hard cases: the 3 pm compared with the weighted gap at 1 µN is named as Johnson's deflection (3.2 pm, computed); the FEM's is 4.9 pm"),
    ("verification.md",
     r"an interior node 60 nm from the contact line",
     r"an interior node [0-9]+ nm from the contact line",
     "hard cases, defect: 60 nm was the moved node's x coordinate; its distance from the contact line is 46 nm (tests/hard_cases.rs asserts it)"),
    ("verification.md",
     r"accepted, residual 1e-12,",
     rf"accepted, residual below {NUM},",
     "hard cases: a round-off residual is stated as the bound the test asserts (1e-11; measured 1.3e-12)"),
]

# Keys whose values changed by design, with the change that explains it.
DESIGN = {
    "solves": "issue 16: a contact load needs no column solves (the condensed "
              "system comes from one pruned forward solve; before, the trailing block) "
              "and, with W kept, one solve per load (a forward and a backward sweep)",
    "factor_nnz": "issue 16: the METIS order is postordered (other supernodes); contact keeps the plain ordering (forward-solve condensation)",
    "factor_precision": "new output (issue 16: f32 factor where f64 does not fit)",
    "candidate_rows": "new output (issue 16)",
    "trailing_dofs": "new output (issue 16)",
    "full_solve_columns": "new output (issue 16)",
    "log": "new output: the active-set iteration log (issue 15)",
}
# Keys that are round-off themselves: both values must stay below the bound.
BOUNDED = {"max_penetration_m": 1e-18, "force_balance_rel": 1e-8, "residual": 1e-8}
# Files whose numbers come from a contact solve: since issue 16 orders the
# contact DOFs last, every solve changes at round-off (measured <= 2e-12
# relative); they must agree to ROUNDOFF relative to the largest value of
# the same key group.
# Since issue 16 (tree-parallel branch) the METIS node order is postordered
# on its elimination tree before faer's symbolic analysis: the same fill in
# exact arithmetic, but other supernodes (factor_nnz counts their
# amalgamation zeros) and another summation order, so the elasticity scenes
# change at round-off too (measured <= 3e-11 of the largest value).
ROUNDOFF_FILES = ("fig9/*", "run/*/result.json")
ROUNDOFF = 1e-9


def magnitude(v):
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return abs(v)
    if isinstance(v, dict):
        return max([magnitude(x) for x in v.values()] + [0.0])
    if isinstance(v, list):
        return max([magnitude(x) for x in v] + [0.0])
    return 0.0


def close(a, b, scale):
    try:
        a, b = float(a), float(b)
    except (TypeError, ValueError):
        return False
    return abs(a - b) <= ROUNDOFF * max(abs(a), abs(b), scale)


def cmp_json(a, b, where, out, roundoff=False, scale=0.0, notes=None):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in TIMING_KEYS:
                continue
            if roundoff and k in DESIGN:
                notes.add(f"{k}: {DESIGN[k]}")
                continue
            if roundoff and k in BOUNDED and k in a and k in b:
                if not (abs(a[k] or 0) <= BOUNDED[k] and abs(b[k] or 0) <= BOUNDED[k]):
                    out.append(f"{where}.{k}: {a[k]!r} vs {b[k]!r} (bound {BOUNDED[k]})")
                continue
            if k not in a or k not in b:
                out.append(f"{where}.{k}: only in {'A' if k in a else 'B'}"
                           f" ({a.get(k, b.get(k))!r})")
                continue
            sc = magnitude(a[k]) if where == "" else scale
            if where == "" and k in ("reaction", "support_reaction"):
                # Forces that should vanish: on the scale of the load.
                sc = max(magnitude(a.get("reaction")),
                         magnitude(a.get("contact", {}).get("contact_force_N")))
            cmp_json(a[k], b[k], f"{where}.{k}", out, roundoff, sc, notes)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{where}: length {len(a)} vs {len(b)}")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            cmp_json(x, y, f"{where}[{i}]", out, roundoff, scale, notes)
    elif a != b and not (roundoff and close(a, b, scale)):
        out.append(f"{where}: {a!r} vs {b!r}")


def cmp_csv(pa, pb, out, roundoff=False, notes=None):
    ra = list(csv.DictReader(open(pa)))
    rb = list(csv.DictReader(open(pb)))
    if len(ra) != len(rb):
        out.append(f"{pa.name}: {len(ra)} vs {len(rb)} rows")
        return
    for i, (x, y) in enumerate(zip(ra, rb)):
        for k in sorted(set(x) | set(y)):
            if k in TIMING_KEYS:
                continue
            if roundoff and k in DESIGN:
                notes.add(f"{k}: {DESIGN[k]}")
                continue
            if roundoff and k in BOUNDED:
                va, vb = float(x.get(k) or 0), float(y.get(k) or 0)
                if not (abs(va) <= BOUNDED[k] and abs(vb) <= BOUNDED[k]):
                    out.append(f"{pa.name} row {i} {k}: {va} vs {vb} (bound {BOUNDED[k]})")
                continue
            if x.get(k) != y.get(k) and not (roundoff and close(x.get(k), y.get(k), 0.0)):
                out.append(f"{pa.name} row {i} {k}: {x.get(k)!r} vs {y.get(k)!r}")


def cmp_md(pa, pb, rel, out, known):
    la = [l for l in open(pa).read().splitlines() if not VOLATILE_LINE.search(l)]
    lb = [l for l in open(pb).read().splitlines() if not VOLATILE_LINE.search(l)]
    for glob, ra, rb, reason in KNOWN_MD:
        if not rel.match(glob):
            continue
        n = 0
        for lines, pattern in ((la, ra), (lb, rb)):
            for i, l in enumerate(lines):
                lines[i], k = re.subn(pattern, "<known>", l)
                if lines is la:
                    n += k
        if n:
            known.append(f"{n} known ({reason})")
    import difflib
    d = list(difflib.unified_diff(la, lb, str(pa), str(pb), lineterm="", n=0))
    out.extend(d[:200])


def main(a, b):
    a, b = Path(a), Path(b)
    diffs = {}
    notes = set()
    for pa in sorted(a.rglob("*")):
        if pa.is_dir() or pa.suffix in (".svg", ".txt") or pa.name in ("COMMIT", "README.md"):
            continue
        rel = pa.relative_to(a)
        pb = b / rel
        out = []
        known = []
        if pa.suffix == ".sha256":
            # A large file recorded by its hash (the latch history).
            data = b / rel.with_suffix("")
            hashed = b / rel
            want = pa.read_text().split()[0]
            if data.exists():
                got = hashlib.sha256(data.read_bytes()).hexdigest()
            elif hashed.exists():
                got = hashed.read_text().split()[0]
            else:
                got = None
            if got != want:
                out.append(f"sha256 {got} vs {want}")
            pb = pa
        if not pb.exists():
            out.append("missing in B")
        elif pa.suffix == ".sha256":
            pass
        elif pa.suffix == ".json":
            ro = any(rel.match(g) for g in ROUNDOFF_FILES)
            cmp_json(json.load(open(pa)), json.load(open(pb)), "", out, ro, 0.0, notes)
        elif pa.suffix == ".csv":
            ro = any(rel.match(g) for g in ROUNDOFF_FILES)
            cmp_csv(pa, pb, out, ro, notes)
        elif pa.suffix == ".md":
            cmp_md(pa, pb, rel, out, known)
        else:
            if pa.read_bytes() != pb.read_bytes():
                out.append("bytes differ")
        for glob, key, reason in KNOWN:
            if rel.match(glob):
                if key is None:
                    keep = []
                else:
                    keep = [o for o in out if not o.startswith(f".{key}") and f".{key}." not in o]
                if len(keep) != len(out):
                    known.append(f"{len(out) - len(keep)} known ({reason})")
                out = keep
        if out or known:
            diffs[str(rel)] = (out, known)
    bad = 0
    for rel, (out, known) in diffs.items():
        for k in known:
            print(f"{rel}: {k}")
        for o in out[:40]:
            print(f"{rel}: {o}")
        if len(out) > 40:
            print(f"{rel}: ... {len(out) - 40} more")
        bad += len(out)
    for n in sorted(notes):
        print(f"changed by design: {n}")
    if any(True for _ in ROUNDOFF_FILES):
        print(f"solve outputs compared to {ROUNDOFF:.0e} relative (round-off of the "
              "reordered factor, issue 16); all other numbers exactly")
    print(f"same_answers: {'identical' if bad == 0 else f'{bad} differences'}"
          f" ({a} vs {b})")
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
