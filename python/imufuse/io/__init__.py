"""Reading and writing recordings.

    load(path)            one file -> Recording (.hdf5/.h5 or .mat: BROAD layout; .csv: generic CSV)
    load_trials(paths)    files and folders -> Trials (a list of Recording, with notes on what was skipped)
    save(recording, path) .hdf5/.h5 (BROAD layout plus time/temperature) or .csv; load() reads both back
    write_replay(path, ...) the replay file of the QEMU board (imufuse.io.replay)

Every reader returns the one in-memory type, imufuse.recording.Recording, in the units of docs/conventions.md.
A file that cannot be read raises RecordingFileError (a ValueError) whose message names the file and the
problem. Facts worth knowing that are not errors (NaN runs, dropped duplicate rows) are in
recording.metadata["notes"].
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable, Optional, Union

from imufuse.io.broad import HDF5_SUFFIXES, MAT_SUFFIXES, read_broad, read_trials_index
from imufuse.io.checks import RecordingFileError
from imufuse.io.csv import read_csv, write_csv
from imufuse.io.native import write_hdf5
from imufuse.io.replay import write_replay
from imufuse.recording import Recording

__all__ = ["load", "load_trials", "save", "Trials", "RecordingFileError", "read_broad", "read_csv",
           "write_csv", "write_hdf5", "write_replay", "SUFFIXES"]

CSV_SUFFIXES = (".csv",)
SUFFIXES = HDF5_SUFFIXES + MAT_SUFFIXES + CSV_SUFFIXES

PathLike = Union[str, Path]


def load(path: PathLike, **csv_options: Any) -> Recording:
    """One recording from a file; the format follows the suffix. CSV options: see imufuse.io.csv.read_csv."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in HDF5_SUFFIXES + MAT_SUFFIXES:
        if csv_options:
            raise ValueError(f"{path}: options {sorted(csv_options)} apply to CSV files only")
        return read_broad(path)
    if suffix in CSV_SUFFIXES:
        return read_csv(path, **csv_options)
    if path.is_dir():
        raise RecordingFileError(path, "is a folder: use load_trials() for a folder of trials")
    raise RecordingFileError(path, f"unknown file type {suffix!r} (known: {', '.join(SUFFIXES)})")


def save(recording: Recording, path: PathLike) -> Path:
    """Write `recording` to `path`; .hdf5/.h5 or .csv, chosen by the suffix. Returns the path."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in HDF5_SUFFIXES:
        return write_hdf5(recording, path)
    if suffix == ".csv":
        return write_csv(recording, path)
    raise RecordingFileError(path, f"cannot write {suffix!r} files (use .hdf5, .h5 or .csv)")


class Trials(list):
    """Recordings loaded from files and folders, in order, with `notes` on files listed but not found and
    `groups`: the group names in the order trials.json gives them (empty without trials.json)."""

    def __init__(self, recordings: Iterable[Recording] = (), notes: Optional[list[str]] = None,
                 groups: Optional[list[str]] = None) -> None:
        super().__init__(recordings)
        self.notes: list[str] = notes or []
        self.groups: list[str] = groups or []


def load_trials(paths: Union[PathLike, Iterable[PathLike]], **csv_options: Any) -> Trials:
    """Recordings from files and folders. A folder contributes its recordings (sorted by name).

    When a folder holds trials.json, its trial names and groups are used: each recording's metadata gets
    "groups" and "description"; trials it lists that are absent from the folder are skipped with a note (the
    shared BROAD folder holds 15 of the 39 trials).
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    trials = Trials()
    for path in map(Path, paths):
        if path.is_dir():
            _load_folder(path, trials, csv_options)
        elif not path.exists():
            raise RecordingFileError(path, "no such file or folder")
        else:
            recording = load(path, **csv_options)
            index = read_trials_index(path.parent)
            if index is not None:
                _apply_index(recording, index, trials)
            trials.append(recording)
    return trials


def _load_folder(folder: Path, trials: Trials, csv_options: dict[str, Any]) -> None:
    files = sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in SUFFIXES)
    index = read_trials_index(folder)
    if index is not None:
        present = {p.stem for p in files}
        absent = [name for name in index["trials"] if name not in present]
        if absent:
            trials.notes.append(f"{folder}: {len(absent)} of the {len(index['trials'])} trials listed in "
                                f"trials.json are not in the folder and are skipped ({', '.join(absent[:3])}"
                                f"{', ...' if len(absent) > 3 else ''})")
    if not files:
        raise RecordingFileError(folder, f"no recordings in the folder (looked for {', '.join(SUFFIXES)})")
    for path in files:
        recording = load(path, **csv_options) if path.suffix.lower() in CSV_SUFFIXES else load(path)
        if index is not None:
            _apply_index(recording, index, trials)
        trials.append(recording)


def _apply_index(recording: Recording, index: dict[str, Any], trials: Trials) -> None:
    for group in index.get("groups", []):
        name = group.get("name") if isinstance(group, dict) else str(group)
        if name and name not in trials.groups:
            trials.groups.append(name)
    entry = index["trials"].get(recording.name)
    if isinstance(entry, dict):
        recording.metadata["groups"] = list(entry.get("groups", []))
        recording.metadata["description"] = str(entry.get("description", ""))
