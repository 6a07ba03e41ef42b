"""The reader: Qiskit's Rust reader and the openqasm3 grammar reader give the same circuit; errors name
the file and the line; qasm2 files read through qiskit.qasm2."""

import os

import numpy as np
import openqasm3
import pytest
from qiskit.quantum_info import Statevector

from conftest import scene_path
from qrmc.compile.compiler import compile_scene
from qrmc.errors import InputError
from qrmc.qasm.reader import load_qasm_circuit, parse_program


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    base = tmp_path_factory.mktemp("reader")
    return {t: compile_scene(scene_path("tiny2d"), str(base / t), target=t) for t in ("openqasm", "braket")}


def signature(qc):
    """Gates, qubits, clbits and parameters as exact float64 bit patterns."""
    return [(inst.operation.name, tuple(qc.find_bit(q).index for q in inst.qubits),
             tuple(qc.find_bit(c).index for c in inst.clbits),
             tuple(np.float64(p).tobytes() for p in inst.operation.params)) for inst in qc.data]


@pytest.mark.parametrize("target", ["openqasm", "braket"])
def test_rust_and_grammar_readers_give_identical_circuits(tiny, target):
    res = tiny[target]
    by_size = sorted(res.manifest["files"], key=lambda e: os.path.getsize(os.path.join(res.out_dir, e["file"])))
    for entry in (by_size[0], by_size[len(by_size) // 2], by_size[-1]):
        path = os.path.join(res.out_dir, entry["file"])
        fast = load_qasm_circuit(path, target, reader="rust")
        slow = load_qasm_circuit(path, target, reader="grammar")
        assert fast.num_qubits == slow.num_qubits == entry["num_qubits"]
        assert len(fast.data) > 0 and signature(fast) == signature(slow)
        assert fast.global_phase == slow.global_phase
        a = Statevector(fast.remove_final_measurements(inplace=False))
        b = Statevector(slow.remove_final_measurements(inplace=False))
        assert np.array_equal(a.data, b.data)


def test_grammar_fast_path_matches_openqasm3_parse():
    """The SLL fast path (openqasm3's generated parser, pinned in pyproject.toml) builds the same AST as
    openqasm3.parse's full LL prediction."""
    text = ('OPENQASM 3.0;\ninclude "stdgates.inc";\nqubit[3] q;\nbit[1] c;\nu3(0.1, -2.5e-07, 3.0) q[0];\n'
            'ctrl(2) @ z q[0], q[1], q[2];\ncx q[0], q[2];\nc[0] = measure q[2];\n')
    assert openqasm3.dumps(parse_program(text)) == openqasm3.dumps(openqasm3.parse(text))


@pytest.mark.parametrize("text,line,word", [
    ("", 1, "empty"),
    ("\n\n   \n", 1, "empty"),
    ("OPENQASM 3.0;\nqubit[2] q;\ncx q[0] q[1];\n", 3, "column"),
    ('OPENQASM 3.0;\ninclude "stdgates.inc";\nqubit[2] q;\nfoo q[0];\n', 4, "foo"),
    ('OPENQASM 3.0;\ninclude "stdgates.inc";\nqubit[2] q;\nctrl @ x q[0], q[1];\nbar q[1];\n', 5, "bar"),
    ("OPENQASM 3.0;\nqubit[2] q;\nU(1.0, 2.0 q[0];\n", 3, "column"),
])
def test_parse_errors_name_the_file_and_line(tmp_path, text, line, word):
    bad = tmp_path / "bad.qasm"
    bad.write_text(text)
    with pytest.raises(InputError) as info:
        load_qasm_circuit(str(bad))
    assert info.value.line == line and f"bad.qasm:{line}:" in str(info.value)
    assert word in str(info.value)


def test_qasm2_errors_name_the_line(tmp_path):
    bad = tmp_path / "bad2.qasm"
    bad.write_text('OPENQASM 2.0;\ninclude "qelib1.inc";\nqreg q[1];\nfoo q[0];\n')
    with pytest.raises(InputError) as info:
        load_qasm_circuit(str(bad), "qasm2")
    assert info.value.line == 4 and "bad2.qasm:4:" in str(info.value)


def test_rust_refusal_falls_back_to_the_grammar(tmp_path):
    """ctrl(3) @ z is refused by Qiskit's Rust reader (qiskit 2.6) and read by the grammar reader."""
    path = tmp_path / "mc.qasm"
    path.write_text('OPENQASM 3.0;\ninclude "stdgates.inc";\nqubit[4] q;\nx q[0];\nx q[1];\nx q[2];\n'
                    'h q[3];\nctrl(3) @ z q[0], q[1], q[2], q[3];\nh q[3];\n')
    qc = load_qasm_circuit(str(path))
    probs = Statevector(qc).probabilities()
    assert abs(probs[0b1111] - 1) < 1e-12  # the controlled z flipped q[3] between the h gates
