"""CLI: the bundled presets, listed by kind, and exported into a folder for editing."""

from pathlib import Path

import click

from shiproll.descriptions.presets import COUPLED, COUPLED_KINDS, COUPLED_PRESETS, KINDS, PRESET_REGISTRY, TANK, preset_files
from shiproll.interfaces.cli._common import PresetOption, _emit, cli, json_option


def _commands_by_kind() -> dict[str, list[str]]:
    """{kind: ['mathieu params', 'forced --tank-preset', ...]}: the commands whose preset option takes it."""
    found: dict[str, list[str]] = {kind: [] for kind in {**KINDS, **COUPLED_KINDS}}

    def walk(command, path):
        for name, sub in getattr(command, "commands", {}).items():
            walk(sub, [*path, name])
        for param in getattr(command, "params", []):
            if isinstance(param, PresetOption):
                flag = "" if param.opts[0] == "--preset" else f" {param.opts[0]}"
                for kind in param.kinds:
                    found[kind].append(" ".join(path) + flag)

    walk(cli, [])
    return found


def _entry(preset, commands) -> dict:
    kind = preset.kind if preset.kind in COUPLED_KINDS else None
    return {"name": preset.name, "kind": preset.kind, "description": preset.description,
            "bundled_file": f"{preset.file} [{preset.name}]" if preset.kind == TANK else (preset.file or None),
            "exports": [name for name, _ in preset_files(preset.name, kind)], "commands": commands[preset.kind]}


@cli.group()
def presets():
    """The bundled inputs (ships, hulls, tanks, linear systems): list them, or export one to edit.

    Each command that takes --preset accepts the presets of the kinds it can use; 'presets list'
    shows which.
    """


@presets.command("list", short_help="Every bundled preset: name, kind, what it is, the commands that take it.")
@click.option("--kind", type=click.Choice([*KINDS, *COUPLED_KINDS]), help="Only the presets of this kind.")
@json_option
def presets_list(kind, as_json):
    """Every bundled preset: its name, its kind, one line on what it is, the commands that take it.

    The coupled model's files (kind 'coupled model', for simulate, map and study) are listed apart
    (JSON: 'coupled_model_presets'): their names may also be presets of another kind, e.g. 'trawler'
    is the study file of the roll and Mathieu commands and the model file of simulate and map.
    """
    commands = _commands_by_kind()
    entries = [_entry(p, commands) for p in PRESET_REGISTRY.values() if kind is None or p.kind == kind]
    coupled = [_entry(p, commands) for p in COUPLED_PRESETS.values() if kind is None or p.kind == kind]
    lines = []
    for k, what in {**KINDS, **COUPLED_KINDS}.items():
        group = [e for e in entries + coupled if e["kind"] == k]
        if not group:
            continue
        lines.append(f"{k}: {what}")
        lines.append(f"  taken by: {', '.join(commands[k])}")
        width = max(len(e["name"]) for e in group)
        lines += [f"  {e['name']:{width}s}  {e['description']}" for e in group]
    lines.append("'shiproll presets export NAME DIR' writes a preset's files into DIR to edit "
                 f"(add --kind '{COUPLED}' for a coupled model file).")
    _emit({"presets": entries, "coupled_model_presets": coupled}, as_json, lines)


@presets.command("export", short_help="Write the files of a preset into a folder, to edit.")
@click.argument("name")
@click.argument("directory", metavar="DIR", type=click.Path(path_type=Path))
@click.option("--kind", type=click.Choice([COUPLED]),
              help=f"Export the {COUPLED} preset of this name (a model file for simulate, map and study) instead.")
@json_option
def presets_export(name, directory, kind, as_json):
    """Write the files of preset NAME into DIR (created if its parent exists) for editing: a study
    with the hull file it names and that hull as offsets (x, z, y) beside it, so that the copy loads
    from DIR (the hull file's header says how to change the form's length, breadth, depth, ...
    instead); a tank as a study file with its [tank] section; an analytic hull as offsets. An
    existing file is never overwritten (one already there with the same text is kept).

    'trawler' exports the study file of the roll and Mathieu commands (trawler.toml, with its
    hull); with --kind 'coupled model' it exports the coupled model file of simulate, map and study
    (trawler_model.toml, with its hull).
    """
    from shiproll.interfaces.output import write_new_files

    texts = preset_files(name, kind)  # checks NAME
    written, kept = write_new_files(texts, directory, "DIR")
    preset = (COUPLED_PRESETS if kind else PRESET_REGISTRY)[name]
    commands = _commands_by_kind()[preset.kind]
    files = [str(Path(directory) / n) for n, _ in texts]
    summary = {"preset": name, "kind": preset.kind, "files": files, "written": [str(p) for p in written],
               "already_there": [str(p) for p in kept]}
    lines = [f"the {preset.kind} preset {name!r} in {directory}:",
             *(f"  {p}{' (already there, identical: kept)' if p in map(str, kept) else ''}" for p in files)]
    if commands:
        lines.append(f"use it as FILE of: {', '.join(c for c in commands if ' --' not in c)}")
    _emit(summary, as_json, lines)
