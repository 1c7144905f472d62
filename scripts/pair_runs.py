"""Pair recorded runs episode by episode: SR and SPL differences with 95% paired bootstrap
intervals and McNemar's exact test, each run against a reference run of the same episodes.

    python -m scripts.pair_runs docs/results/ablation_trained/Cog-GA_full \\
        docs/results/ablation_trained/rationalization_own docs/results/ablation_trained/cognitive_map_own
    python -m scripts.pair_runs runs/eval/a/cog-ga runs/eval/b/cog-ga --episodes 0:150 --markdown pairs.md
    python -m scripts.pair_runs docs/results/headline_test/cog-ga docs/results/test_human_rooms/cog-ga --wordings

The first folder is the reference (B in every row); each folder is a run folder (``episodes.jsonl``
with its ``run.json``). Only episode indices in both runs (and in ``--episodes``) are paired, and
runs of different splits, or whose common indices name other routes, are refused; with ``--wordings``,
runs of the same routes in other words (``test_human`` or ``test_human_generated`` against ``test@v3``,
``val_unseen@v1`` against ``val_unseen``) are paired too, still route by route. A reading tool:
it runs nothing and chooses nothing, so reading test records with it is allowed; the protocol
still makes choices on validation splits only.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from agents.runner import load_records
from agents.tables import PAIRED_HEAD, markdown_table, ok_records, paired_rows
from vlnce_gym.episodes.splits import parse_split


def _range(text: str) -> range:
    try:
        start, stop = (int(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected START:STOP such as 0:150, got {text!r}") from None
    if not 0 <= start < stop:
        raise argparse.ArgumentTypeError(f"need 0 <= START < STOP, got {text!r}")
    return range(start, stop)


def load_run(folder: Path) -> tuple[str, dict[int, dict]]:
    """(split, finished records by episode index) of a run folder; ValueError with a sentence if it is not one."""
    if not (folder / "episodes.jsonl").exists():
        raise ValueError(f"{folder} holds no episodes.jsonl; pass a run folder such as runs/eval/x/cog-ga.")
    meta = json.loads((folder / "run.json").read_text()) if (folder / "run.json").exists() else {}
    return str(meta.get("split", "?")), ok_records(load_records(folder / "episodes.jsonl"))


def routes_of(split: str) -> str:
    """The route set a split words: 'test' for 'test@v3', 'test_human' and 'test_human_generated'."""
    base = parse_split(split)[0]
    for suffix in ("_human_generated", "_human"):
        if base.endswith(suffix):
            return base[:-len(suffix)]
    return base


def pair_table(folders: list[Path], episodes: range | None = None, wordings: bool = False) -> str:
    """The Markdown table: one line per run (its SR / SPL on the episodes it shares with the
    reference), then one paired line per run against the reference (``folders[0]``). With
    ``wordings``, runs of splits that word the same routes differently pair as well."""
    runs = {}
    for folder in folders:
        split, records = load_run(folder)
        if episodes is not None:
            records = {i: r for i, r in records.items() if i in episodes}
        runs[str(folder)] = (split, records)
    ref = str(folders[0])
    ref_split, ref_records = runs[ref]
    for name, (split, records) in runs.items():
        same_routes = routes_of(split) == routes_of(ref_split)
        if split != ref_split and not (wordings and same_routes):
            hint = " (the same routes in other words: add --wordings)" if same_routes else ""
            raise ValueError(f"{name} ran split {split!r} but the reference {ref} ran {ref_split!r}; "
                             f"pair runs of the same split{hint}.")
        for i in set(records) & set(ref_records):
            if records[i].get("episode_id") != ref_records[i].get("episode_id"):
                raise ValueError(f"episode index {i} is route {records[i].get('episode_id')!r} in {name} but "
                                 f"{ref_records[i].get('episode_id')!r} in {ref}; these runs did not run the same episodes.")
    per_run = []
    for name, (_, records) in runs.items():
        common = sorted(set(records) & set(ref_records))
        sr = sum(records[i]["sr"] for i in common) / max(1, len(common))
        spl = sum(records[i]["spl"] for i in common) / max(1, len(common))
        per_run.append([name, len(common), f"{sr:.3f}", f"{spl:.3f}"])
    records = {name: r for name, (_, r) in runs.items()}
    paired = paired_rows(records, [(name, ref) for name in runs if name != ref])
    splits = sorted({split for split, _ in runs.values()})
    head = f"split {ref_split}" if len(splits) == 1 else f"splits {', '.join(splits)} (the same routes, other words)"
    return "\n\n".join([f"{head}; reference (B): {ref}",
                        markdown_table(["run", "episodes", "SR", "SPL"], per_run), markdown_table(PAIRED_HEAD, paired)])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", type=Path, help="run folders; the first is the reference")
    p.add_argument("--episodes", type=_range, default=None, metavar="START:STOP",
                   help="pair only these episode indices (half-open)")
    p.add_argument("--markdown", default=None, help="also write the table to this file")
    p.add_argument("--wordings", action="store_true",
                   help="also pair runs of splits that word the same routes differently (test_human with test@v3)")
    args = p.parse_args(argv)
    if len(args.runs) < 2:
        print("pair_runs: name a reference run and at least one run to pair with it.", file=sys.stderr)
        return 2
    try:
        table = pair_table(args.runs, args.episodes, args.wordings)
    except ValueError as err:
        print(f"pair_runs: {err}", file=sys.stderr)
        return 2
    print(table)
    if args.markdown:
        Path(args.markdown).write_text(table + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
