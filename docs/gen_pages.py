"""The site's generated pages, made when it builds (mkdocs-gen-files).

- The home page is README.md, the contributing page CONTRIBUTING.md and the changelog
  CHANGELOG.md, with their links into ``docs/`` made relative to the site: each text is written
  once, where GitHub shows it.
- The API reference: an overview, a page per public module of ``rbt_arena``, ``bots`` and
  ``tournaments``, each rendered from its docstrings by mkdocstrings, and the reference's
  navigation (mkdocs-literate-nav).
"""

from __future__ import annotations

import re
from pathlib import Path

import mkdocs_gen_files

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("rbt_arena", "bots", "tournaments")
FROM_ROOT = {"index.md": "README.md", "contributing.md": "CONTRIBUTING.md", "changelog.md": "CHANGELOG.md"}


def site_links(text: str) -> str:
    """A root file's Markdown links as the site has them: ``docs/x.md`` is ``x.md``, and the root
    files are their pages."""
    text = re.sub(r"\]\(docs/", "](", text)
    for page, root_file in FROM_ROOT.items():
        text = text.replace(f"]({root_file})", f"]({page})").replace(f"]({root_file}#", f"]({page}#")
    return text


for name, root_file in FROM_ROOT.items():
    with mkdocs_gen_files.open(name, "w") as out:
        out.write(site_links((ROOT / root_file).read_text()))
    mkdocs_gen_files.set_edit_path(name, root_file)

OVERVIEW = """# API reference

A page per public module of the three packages, made from their docstrings, in the order the
layers import one another: `rbt_arena` (the rules, the env, beliefs, the fully observable game,
exact evaluation and the equilibrium), then `bots` (the bot interface, the built-in bots, the
fast runner, the Gymnasium and vector envs), then `tournaments` (configs, running, storage,
statistics, reports, the studies, the server and the command line). The names users start from:
[`rbt_arena.Game`][rbt_arena.rules.game.Game] and [`rbt_arena.State`][rbt_arena.rules.state.State],
[`rbt_arena.env`][rbt_arena.envs.aec.env], [`bots.Bot`][bots.base.Bot] and
[`bots.PolicyBot`][bots.base.PolicyBot], [`bots.load`][bots.loading.load],
[`tournaments.config.TournamentConfig`][tournaments.config.TournamentConfig] and
[`run_tournament`][tournaments.tournament.run_tournament].
"""

with mkdocs_gen_files.open("api/index.md", "w") as out:
    out.write(OVERVIEW)

nav = mkdocs_gen_files.Nav()
nav["Overview"] = "index.md"
for package in PACKAGES:
    for source in sorted((ROOT / package).rglob("*.py")):
        parts = source.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if parts[-1] == "__main__" or any(p.startswith("_") for p in parts):
            continue
        package_page = source.name == "__init__.py"
        page = Path("api", *parts, "index.md") if package_page else Path("api", *parts).with_suffix(".md")
        nav[parts] = page.relative_to("api").as_posix()
        with mkdocs_gen_files.open(page, "w") as out:
            out.write(f"::: {'.'.join(parts)}\n")
        mkdocs_gen_files.set_edit_path(page, str(source.relative_to(ROOT)))

with mkdocs_gen_files.open("api/SUMMARY.md", "w") as out:
    out.writelines(nav.build_literate_nav())
