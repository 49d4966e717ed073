"""The sympy Lagrangian generator (robot._lagrange) on links it is given, not the PUMA's own."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import sympy

from fti_analysis._generated import puma560_arm3 as cached
from fti_analysis.paper import puma560
from fti_analysis.robot import DHLink, SerialArm, Tool, _lagrange

#: A three-link arm that is not the PUMA: other twists, lengths and offsets, a product
#: of inertia, a mass on every link.  (A twist that is no multiple of pi/2 derives too,
#: but takes sympy half a minute.)
OTHER = (
    DHLink(
        d=0.3, a=0.05, alpha=-math.pi / 2, m=3.0, r=(0.0, 0.1, 0.02), I=(0.02, 0.01, 0.02, 0, 0, 0)
    ),
    DHLink(
        d=0.1,
        a=0.4,
        alpha=math.pi / 2,
        m=2.0,
        r=(-0.2, 0.01, 0.0),
        I=(0.01, 0.03, 0.03, 0.001, 0, 0),
    ),
    DHLink(a=0.1, m=1.0, r=(-0.05, 0.0, 0.03), I=(0.004, 0.003, 0.002, 0, 0, 0), name="forearm"),
)
D4_OTHER = 0.25


def _body(source: str) -> str:
    """The generated functions, without the module's docstring and constants."""
    return source[source.index("\n\n\ndef fkine(") :]


def test_the_default_header_names_the_generator_and_the_functions_are_the_committed_ones():
    # the kernels depend on the links and d4 only; the docstring and the digest are the
    # caller's (the paper's), and without them the module still carries SYMPY_VERSION
    source = _lagrange.generate_source(puma560.LINKS, puma560.D4)
    assert source.startswith(f'"""{_lagrange.DOCSTRING}"""\n\nfrom math import cos, sin\n\n')
    assert "PARAMETER_DIGEST" not in source and "SYMPY_VERSION = " in source
    committed = open(cached.__file__).read()
    assert _body(source) == _body(committed)


def test_a_non_puma_arm_is_derived_equal_to_serial_arm():
    # the generator takes its links as input: an arm of other links, derived with sympy,
    # against the general recursive kernels of SerialArm (tool point at (0, 0, d4))
    f = _lagrange.compile_functions(OTHER, D4_OTHER)
    im = (0.3, 0.2, 0.1)
    ref = SerialArm(OTHER, tool=Tool(tcp=(0.0, 0.0, D4_OTHER)), armature=im, gravity=(0, 0, -9.81))
    p = (0.0, 0.0, 0.0, D4_OTHER, *im, 9.81)
    rng = np.random.default_rng(3)
    for _ in range(20):
        q, qd = rng.uniform(-3.0, 3.0, 3), rng.uniform(-2.0, 2.0, 3)
        D, h, J, jdqd = (np.array(x) for x in np.split(f["terms"](q, qd, p), [9, 12, 21]))
        np.testing.assert_allclose(D.reshape(3, 3), ref.inertia(q), rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(h, ref.h(q, qd), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(J.reshape(3, 3), ref.jacobian(q)[:3], rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(jdqd, ref.jdot_qdot(q, qd)[:3], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(f["fkine"](q, p), ref.fkine(q)[:3, 3], rtol=1e-12, atol=1e-13)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"offset": 0.1}, "offset"),
        ({"flip": True}, "flip"),
        ({"convention": "modified"}, "convention"),
        ({"joint": "prismatic"}, "joint"),
    ],
)
def test_links_the_derivation_does_not_model_are_refused_naming_the_field(change, field):
    links = (OTHER[0], dataclasses.replace(OTHER[1], name="elbow", **change), OTHER[2])
    with pytest.raises(ValueError, match=rf"link 2 \('elbow'\): field {field} must be"):
        _lagrange.derive(links, D4_OTHER)


def test_the_paper_arm_refuses_an_offset_link_rather_than_ignore_it():
    from fti_analysis.paper.arm import Arm

    shifted = dataclasses.replace(puma560.LINKS[1], offset=0.2)
    assert puma560.parameter_digest((puma560.LINKS[0], shifted, puma560.LINKS[2])) != (
        cached.PARAMETER_DIGEST
    )
    with pytest.raises(ValueError, match=r"field offset must be 0.0"):
        Arm((puma560.LINKS[0], shifted, puma560.LINKS[2]))


def test_wrong_link_counts_and_types_are_refused():
    with pytest.raises(ValueError, match="links must hold 3 links, got 2"):
        _lagrange.derive(OTHER[:2], D4_OTHER)
    with pytest.raises(TypeError, match=r"links\[0\] must be a DHLink"):
        _lagrange.derive(("waist", *OTHER[1:]), D4_OTHER)


def test_the_header_refuses_what_would_not_be_python():
    with pytest.raises(ValueError, match="no backslash"):
        _lagrange._header('a """ b', {})
    with pytest.raises(ValueError, match="upper-case identifiers"):
        _lagrange._header("doc", {"digest": "abc"})
    with pytest.raises(TypeError, match="PARAMETER_DIGEST must be a str"):
        _lagrange._header("doc", {"PARAMETER_DIGEST": 1})
    header = _lagrange._header("doc", {"A": "x"})
    version = sympy.__version__
    assert (
        header
        == f'"""doc"""\n\nfrom math import cos, sin\n\nA = "x"\nSYMPY_VERSION = "{version}"\n'
    )
