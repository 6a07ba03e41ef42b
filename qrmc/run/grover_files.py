"""`qrmc grover`: write Q^k A as QASM files, exactly the circuits an estimator needs on a provider."""

from __future__ import annotations

import os

from qrmc.errors import InputError
from qrmc.qasm import emit_qasm, for_profile
from qrmc.qasm.profiles import PROFILES
from qrmc.qasm.targets import TARGETS, needs_portable
from qrmc.files.atomic import staged_directory, write_json_atomic, write_text_atomic
from qrmc.files.output_folder import GROVER_OUTPUT
from .grover import grover_power
from .oracle_files import load_oracle, read_oracles

__all__ = ["write_grover_powers", "GROVER_MANIFEST"]

GROVER_MANIFEST = "grover.json"


def write_grover_powers(folder, powers, out_dir, *, profile: str = "portable", target: str | None = None,
                        progress=None) -> dict:
    """target None: the compile folder's own target."""
    manifest, entries = read_oracles(folder)
    target = target or manifest.get("target", "openqasm")
    powers = sorted(set(int(k) for k in powers))
    if not powers or powers[0] < 0:
        raise InputError("expected Grover powers k >= 0", field="--powers")
    if target not in TARGETS:
        raise InputError(f"unknown target '{target}'; expected one of {', '.join(TARGETS)}", field="--target")
    if profile not in PROFILES:
        raise InputError(f"unknown profile '{profile}'; expected one of {', '.join(PROFILES)}", field="--profile")
    if needs_portable(target) and profile != "portable":
        raise InputError(f"the {target} target needs the portable profile", field="--profile")
    if progress is not None:
        progress.start(len(entries) * len(powers))
    listing = []
    with staged_directory(out_dir, rule=GROVER_OUTPUT) as stage:
        for entry in entries:
            oracle = load_oracle(entry)
            stem = entry.file[:-5] if entry.file.endswith(".qasm") else entry.file
            for k in powers:
                qc = for_profile(grover_power(oracle, entry.objective, k), profile)
                name = f"{stem}_k{k}.qasm"
                header = (f"qrmc Grover power Q^{k} A of {entry.file} (pixel {list(entry.pixel)}, channel "
                          f"{entry.channel})\nQ = A S0 A^dagger S_chi; oracle calls per shot: {2 * k + 1}\n"
                          f"objective qubit: q[{entry.objective}] (measured into c[0]); "
                          f"Pr(1) = sin^2((2k+1) theta) with a = sin^2 theta")
                write_text_atomic(os.path.join(stage, name),
                                  emit_qasm(qc, header=header, target=target, measure=entry.objective))
                listing.append({"file": name, "oracle": entry.file, "k": k, "objective": entry.objective,
                                "pixel": list(entry.pixel), "channel": entry.channel})
                if progress is not None:
                    progress.advance()
        doc = {"format": "qrmc-grover/1", "source": os.path.abspath(os.fspath(folder)), "powers": powers,
               "profile": profile, "target": target, "files": listing}
        write_json_atomic(os.path.join(stage, GROVER_MANIFEST), doc)
    return doc
