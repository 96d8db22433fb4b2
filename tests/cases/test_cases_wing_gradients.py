import pytest

pytest.importorskip("openaerostruct")

from omffd.cases.wing_study import WingStudy  # noqa: E402
from omffd.cli import main  # noqa: E402


@pytest.mark.parametrize("gradients", [False, True])
def test_wing_study_passes_gradients_to_both_levels(tmp_path, gradients):
    study = WingStudy(tmp_path / "run", "quick", gradients=gradients, reference=False)
    assert study.build_coarse().driver.options["gradients"] is gradients
    assert study.build_fine().driver.options["gradients"] is gradients
    # with gradients each level ends with the polish on the model (none without)
    polish = [study.build_coarse().driver.options["gradient_polish"],
              study.build_fine().driver.options["gradient_polish"]]
    assert polish == ([0.25, 0.5] if gradients else [0.0, 0.0])


def test_cli_wing_help_names_the_gradients_flag(capsys):
    assert main(["wing", "--help"]) == 0
    assert "--gradients" in capsys.readouterr().out
