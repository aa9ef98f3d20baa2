"""Every rendered modelDescription.xml, FMI 2.0 and FMI 3.0, uses only the elements and attributes
that the standard's XSD declares where they stand, with the schemas' wildcards (FMI 3.0's
`<xs:anyAttribute processContents="lax"/>` on nearly every element) taken as errors
(`strict_schema.py`). `xmllint --schema` and fmpy's validation accept any extra attribute
there, so FMI 2.0's `providesDirectionalDerivative` on both FMI 3.0 descriptions (FMI 3.0 calls it
`providesDirectionalDerivatives`) passed them, while a strict importer refused both FMUs and a
lax one never saw the plant's Jacobian.

Checked: the committed golden files (`cargo xtask golden` renders them from the variable tables;
`test_model_description_is_the_committed_golden_file` and xtask's golden test pin the packaged
ones to them) and the descriptions inside every FMU `cargo xtask package` wrote, ours and the
Rust test FMUs (bouncing ball, fault FMU). The C test FMUs of tests/foreign-fmus carry
hand-written descriptions in other exporters' styles, not rendered ones: they are not ours to
hold to this.

Seen failing on the descriptions before the fix: both golden FMI 3.0 files gave
"/fmiModelDescription/ModelExchange: attribute 'providesDirectionalDerivative' is not declared"
(and the same for CoSimulation)."""

import os
import pathlib
import zipfile

import fmpy
import pytest

from conftest import REPO_ROOT, fmu_dir, target_dir
from strict_schema import Schema, violations

SCHEMAS = pathlib.Path(fmpy.__file__).parent / "schema"
GOLDEN = REPO_ROOT / "modelDescription" / "golden"


@pytest.fixture(scope="module")
def schemas():
    return {"2.0": Schema(SCHEMAS / "fmi2" / "fmi2ModelDescription.xsd"),
            "3.0": Schema(SCHEMAS / "fmi3" / "fmi3ModelDescription.xsd")}


def fmi_version(text: str) -> str:
    import xml.etree.ElementTree as ET

    v = ET.fromstring(text).get("fmiVersion")
    assert v in ("2.0", "3.0"), f"fmiVersion {v!r}"
    return v


def rust_test_fmu_dir() -> pathlib.Path:
    return pathlib.Path(os.environ.get("TEST_FMU_DIR") or target_dir() / "test-fmu")


def foreign_fmus() -> set:
    """The file names of the C test FMUs (tests/foreign-fmus: one hand-written description each)."""
    return {p.stem for p in (REPO_ROOT / "tests" / "foreign-fmus" / "xml").rglob("*.xml")}


def rendered_descriptions():
    """(name, xml text) of every description the project renders."""
    out = [(str(p.relative_to(REPO_ROOT)), p.read_text()) for p in sorted(GOLDEN.rglob("*.xml"))]
    foreign = foreign_fmus()
    fmus = sorted(fmu_dir().rglob("*.fmu")) + sorted(rust_test_fmu_dir().rglob("*.fmu"))
    for fmu in fmus:
        if fmu.stem in foreign:
            continue
        with zipfile.ZipFile(fmu) as z:
            out.append((str(fmu), z.read("modelDescription.xml").decode()))
    return out


def test_every_rendered_description_uses_only_declared_names(schemas):
    described = rendered_descriptions()
    names = [n for n, _ in described]
    # Both FMUs in both versions, golden and packaged, and the Rust test FMUs.
    assert len([n for n in names if n.startswith("modelDescription/golden/")]) == 4, names
    for fmi3 in (False, True):
        for fmu in ["ehra_plant", "ehra_controller"]:
            path = (fmu_dir() / "fmi3" if fmi3 else fmu_dir()) / f"{fmu}.fmu"
            assert str(path) in names, f"{path} is missing: run `cargo xtask package`"
    versions = {fmi_version(text) for _, text in described}
    assert versions == {"2.0", "3.0"}, versions
    bad = []
    for name, text in described:
        bad += [f"{name}: {v}" for v in violations(schemas[fmi_version(text)], text)]
    assert bad == [], "\n".join(bad)
    print(f"{len(described)} descriptions, every element and attribute declared by the schema")


def test_the_check_refuses_what_the_lax_wildcard_lets_through(schemas):
    """The old FMI 3.0 attribute, an unknown element, misspelt attributes on variables, and an
    FMI 3.0 name on an FMI 2.0 element: each named, by path."""
    plant3 = (GOLDEN / "fmi3" / "ehra_plant.xml").read_text()
    old = plant3.replace("providesDirectionalDerivatives=", "providesDirectionalDerivative=")
    assert old != plant3
    found = violations(schemas["3.0"], old)
    assert any(
        "/fmiModelDescription/ModelExchange: attribute 'providesDirectionalDerivative'" in v for v in found
    ), found
    assert any("/fmiModelDescription/CoSimulation: attribute 'providesDirectionalDerivative'" in v for v in found), found
    extra = plant3.replace("<ModelVariables>", "<ModelVariables><Real name='x' valueReference='1'/>", 1)
    assert any("/fmiModelDescription/ModelVariables/Real: element not declared" in v for v in violations(schemas["3.0"], extra))
    deep = plant3.replace("<Float64 ", "<Float64 quantityx=\"1\" ", 1)
    assert any("/fmiModelDescription/ModelVariables/Float64: attribute 'quantityx'" in v for v in violations(schemas["3.0"], deep))
    plant2 = (GOLDEN / "ehra_plant.xml").read_text()
    deep2 = plant2.replace("<Real ", "<Real quantityx=\"1\" ", 1)
    assert any("/ModelVariables/ScalarVariable/Real: attribute 'quantityx'" in v for v in violations(schemas["2.0"], deep2))
    misspelt = plant2.replace("<CoSimulation ", "<CoSimulation providesDirectionalDerivatives=\"true\" ", 1)
    assert misspelt != plant2
    assert any("CoSimulation: attribute 'providesDirectionalDerivatives'" in v for v in violations(schemas["2.0"], misspelt))


def test_the_schemas_are_the_standards_and_the_wildcards_are_there(schemas):
    """The reading covers what the XSDs declare: the FMI 3.0 interface elements carry the lax
    wildcard (so xmllint alone cannot catch a misspelt attribute there) and declare the names
    the renderer writes."""
    root3 = schemas["3.0"].elements["fmiModelDescription"]
    _, children, _ = schemas["3.0"].allowed(root3)
    me_attrs, _, me_wild = schemas["3.0"].allowed(children["ModelExchange"])
    assert "anyAttribute" in me_wild
    assert {"providesDirectionalDerivatives", "providesAdjointDerivatives", "needsCompletedIntegratorStep"} <= me_attrs
    assert "providesDirectionalDerivative" not in me_attrs
    root2 = schemas["2.0"].elements["fmiModelDescription"]
    _, children2, _ = schemas["2.0"].allowed(root2)
    cs2, _, _ = schemas["2.0"].allowed(children2["CoSimulation"])
    assert "providesDirectionalDerivative" in cs2 and "providesDirectionalDerivatives" not in cs2
