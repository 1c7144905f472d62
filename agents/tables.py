"""Comparison tables: metric means with 95% bootstrap intervals, paired tests, seed summaries.

Every table the package prints comes from here (:mod:`agents.report` re-exports it):
:func:`comparison_table` for a whole comparison, :func:`table_markdown` / :func:`table_html` for
the per-agent table alone. Intervals and tests are :mod:`agents.stats`'s.
"""

from __future__ import annotations

import html
import re

from agents.stats import format_p, format_seeds, mcnemar_exact, mean_interval, paired_difference

COLUMNS = (
    ("ne", "NE", 2),
    ("tl", "TL", 2),
    ("sr", "SR", 3),
    ("osr", "OSR", 3),
    ("spl", "SPL", 3),
    ("ndtw", "nDTW", 3),
    ("sdtw", "SDTW", 3),
    ("steps", "steps", 2),
    ("llm_calls_per_step", "LLM calls/step", 2),
    ("unreadable_answers_per_step", "unreadable/step", 2),
    ("seconds_per_step", "seconds/step", 3),
)
CI_KEYS = ("sr", "spl")
"""Metrics shown with a 95% bootstrap interval over episodes (``summary[key + "_ci"] = [lo, hi]``)."""
SEED_PATTERN = re.compile(r"^(?P<base>.+?)[-_@#:]?seed=?(?P<seed>\d+)$")
"""Agent names read as seeds of one agent: ``cma-seed0``, ``cma@seed1``, ``cma_seed2``."""


def _cells(s: dict) -> list[str]:
    out = []
    for k, _, d in COLUMNS:
        if s.get(k) is None:
            out.append("-")
        elif s.get(f"{k}_ci") is not None:
            lo, hi = s[f"{k}_ci"]
            out.append(f"{s[k]:.{d}f} [{lo:.{min(d, 2)}f}, {hi:.{min(d, 2)}f}]")
        else:
            out.append(f"{s[k]:.{d}f}")
    return out


def _headers() -> list[str]:
    return [f"{h} [95% CI]" if k in CI_KEYS else h for k, h, _ in COLUMNS]


def ok_records(records) -> dict[int, dict]:
    """Episode index -> record, failed episodes left out (accepts a list or a dict of records)."""
    rows = records.values() if isinstance(records, dict) else records
    return {int(r["episode_index"]): r for r in rows if "error" not in r}


def with_intervals(summaries: list[dict], records: dict, seed: int = 0) -> list[dict]:
    """Copies of the summaries with ``sr_ci`` / ``spl_ci`` (95% bootstrap over their episodes).

    Args:
        summaries: One summary per agent (``summary["agent"]`` names it).
        records: Agent name -> its episode records (a list, or the dict ``load_records`` returns).
        seed: Bootstrap seed.
    """
    out = []
    for s in summaries:
        s = dict(s)
        ok = ok_records(records.get(s["agent"], []))
        for k in CI_KEYS:
            if ok and all(k in r for r in ok.values()):
                iv = mean_interval([ok[i][k] for i in sorted(ok)], seed=seed)
                s[f"{k}_ci"] = [round(iv.lo, 4), round(iv.hi, 4)]
        out.append(s)
    return out


def table_markdown(summaries: list[dict]) -> str:
    """One row per agent: episodes, failed, NE ... seconds/step (SR and SPL with their interval if known)."""
    rows = [
        "| agent | episodes | failed | " + " | ".join(_headers()) + " |",
        "|" + "---|" * (len(COLUMNS) + 3),
    ]
    for s in summaries:
        rows.append(
            f"| {s['agent']} | {s.get('episodes', 0)} | {s.get('failed', 0)} | "
            + " | ".join(_cells(s))
            + " |"
        )
    return "\n".join(rows)


def table_html(summaries: list[dict]) -> str:
    """The same table as HTML (class "summary")."""
    return _html_table(
        ["agent", "episodes", "failed", *_headers()],
        [[s["agent"], s.get("episodes", 0), s.get("failed", 0), *_cells(s)] for s in summaries],
        "summary",
    )


def _html_table(head: list, rows: list[list], cls: str) -> str:
    h = "".join(f"<th>{html.escape(str(c))}</th>" for c in head)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>" for row in rows
    )
    return f'<table class="{cls}"><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>'


def markdown_table(head: list, rows: list[list]) -> str:
    """A Markdown table of ``head`` and ``rows`` (cells written with ``str``)."""
    return "\n".join(
        ["| " + " | ".join(map(str, head)) + " |", "|" + "---|" * len(head)]
        + ["| " + " | ".join(map(str, r)) + " |" for r in rows]
    )


def paired_rows(records: dict, pairs: list[tuple[str, str]], seed: int = 0) -> list[list[str]]:
    """One row per (A, B): common episodes, SR difference with McNemar p, SPL difference with its p."""
    rows = []
    for a, b in pairs:
        ra, rb = ok_records(records[a]), ok_records(records[b])
        common = sorted(set(ra) & set(rb))
        if not common:
            rows.append([f"{a} - {b}", 0, "-", "-", "-"])
            continue
        sa, sb = [ra[i]["sr"] for i in common], [rb[i]["sr"] for i in common]
        only_a, only_b, p = mcnemar_exact(sa, sb)
        sr = paired_difference(sa, sb, seed=seed)
        spl = paired_difference(
            [ra[i]["spl"] for i in common], [rb[i]["spl"] for i in common], seed=seed
        )
        rows.append(
            [
                f"{a} - {b}",
                len(common),
                f"{sr.diff:+.2f} [{sr.lo:+.2f}, {sr.hi:+.2f}]",
                f"{only_a} / {only_b}, {format_p(p)}",
                spl.format(),
            ]
        )
    return rows


PAIRED_HEAD = [
    "A - B",
    "common episodes",
    "SR difference [95% CI]",
    "only A / only B solved, McNemar",
    "SPL difference [95% CI], sign-flip p",
]
SEED_HEAD = ["agent", "seeds", "episodes per seed", "SR mean +- sd", "SPL mean +- sd"]


def seed_groups(names: list[str]) -> dict[str, list[str]]:
    """Agent names grouped by :data:`SEED_PATTERN` (only groups of two or more seeds)."""
    groups: dict[str, list[str]] = {}
    for n in names:
        m = SEED_PATTERN.match(n)
        if m:
            groups.setdefault(m["base"], []).append(n)
    return {k: v for k, v in groups.items() if len(v) > 1}


def seed_rows(summaries: list[dict], groups: dict[str, list[str]]) -> list[list[str]]:
    """One row per group of seeds: SR and SPL as mean +- sample sd over the seeds' own means."""
    by = {s["agent"]: s for s in summaries}
    rows = []
    for base, members in groups.items():
        missing = [m for m in members if m not in by]
        if missing:
            raise ValueError(
                f"seed group {base!r} names agents with no summary: {missing}; "
                f"known agents: {sorted(by)}."
            )
        ss = [by[m] for m in members if by[m].get("sr") is not None]
        if not ss:
            continue
        rows.append(
            [
                base,
                len(ss),
                "/".join(str(s.get("episodes", 0)) for s in ss),
                format_seeds([s["sr"] for s in ss]).split(" (")[0],
                format_seeds([s["spl"] for s in ss]).split(" (")[0],
            ]
        )
    return rows


def comparison_table(
    summaries: list[dict],
    records: dict,
    fmt: str = "markdown",
    pairs: list[tuple[str, str]] | None = None,
    reference: str | None = None,
    seeds: dict[str, list[str]] | None = None,
    seed: int = 0,
) -> str:
    """Every comparison table the package prints: metrics with intervals, paired tests, seeds.

    Args:
        summaries: One summary per agent, in display order (``summarize_records`` / ``evaluate``).
        records: Agent name -> its episode records (a list, or ``load_records``'s dict).
        fmt: "markdown" or "html".
        pairs: (A, B) agent pairs to test on their common episodes; default: every agent against
            ``reference`` when given, else every pair.
        reference: The agent the others are compared with (when ``pairs`` is None).
        seeds: Group name -> agent names that are seeds of one agent; default :func:`seed_groups`.
        seed: Bootstrap seed (the tables are deterministic for a given seed).

    Returns:
        The three tables (the seed table only when some agent has several seeds), each headed.
    """
    if fmt not in ("markdown", "html"):
        raise ValueError(f"fmt must be 'markdown' or 'html', got {fmt!r}.")
    names = [s["agent"] for s in summaries]
    missing = [n for n in names if n not in records]
    if missing:
        raise ValueError(
            f"no episode records for {missing}; pass records[agent] for every summary "
            "(e.g. agents.runner.load_records(run / 'episodes.jsonl'))."
        )
    if pairs is None:
        if reference is not None and reference not in names:
            raise ValueError(f"reference {reference!r} is not one of the agents {names}.")
        pairs = (
            [(n, reference) for n in names if n != reference]
            if reference
            else [(a, b) for i, a in enumerate(names) for b in names[i + 1 :]]
        )
    groups = seed_groups(names) if seeds is None else seeds
    main = with_intervals(summaries, records, seed)
    paired = paired_rows(records, pairs, seed)
    by_seed = seed_rows(summaries, groups) if groups else []
    note = (
        "Intervals: 95% percentile bootstrap over episodes (10,000 resamples). Paired rows use "
        "the episodes both agents finished: the SR difference with an exact McNemar test, the "
        "SPL difference with a paired bootstrap interval and a sign-flip permutation p-value."
    )
    if fmt == "markdown":
        parts = [table_markdown(main)]
        if paired:
            parts.append(
                "Paired differences (same episodes):\n\n" + markdown_table(PAIRED_HEAD, paired)
            )
        if by_seed:
            parts.append(
                "Seeds (mean +- sd of per-seed means):\n\n" + markdown_table(SEED_HEAD, by_seed)
            )
        return "\n\n".join(parts + [note])
    parts = [table_html(main)]
    if paired:
        parts.append(
            "<h3>Paired differences (same episodes)</h3>"
            + _html_table(PAIRED_HEAD, paired, "paired")
        )
    if by_seed:
        parts.append(
            "<h3>Seeds (mean +- sd of per-seed means)</h3>"
            + _html_table(SEED_HEAD, by_seed, "seeds")
        )
    return "".join(parts) + f"<p class='note'>{html.escape(note)}</p>"
