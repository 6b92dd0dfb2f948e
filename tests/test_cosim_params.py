"""`gantrytau cosim --param NAME=VALUE` (issue 13 part 4): any parameter of either FMU, checked
before the run."""
import pytest

from gantrytau.cli import main
from gantrytau.core.errors import UserError
from gantrytau.fmu.build import fmus_for
from gantrytau.fmu.master import cosimulate


@pytest.fixture(scope="module")
def folder():
    return fmus_for(None, (2, 3))


def max_error(folder, fmi=2, **params):
    result = cosimulate(folder=folder, fmi=fmi, stop_time=10.0, params={k.replace("__", "."): str(v)
                                                                         for k, v in params.items()})
    return result.summary()["max_tcp_error_m"]


@pytest.mark.parametrize("fmi", (2, 3))
def test_parameters_change_the_run(folder, fmi):
    default = max_error(folder, fmi)
    assert max_error(folder, fmi, Kv=80) < default            # a stiffer position loop follows closer
    assert max_error(folder, fmi, plant__w_max=5.0) > 100 * default  # a speed limit it cannot follow
    assert max_error(folder, fmi, controller__Kv=50) == default      # the default, set explicitly


@pytest.mark.parametrize("params, message", [
    ({"nosuch": "1"}, "no such parameter; the FMUs have controller.Kv"),
    ({"Kv": "1e9"}, "within [0.0, 10000.0]"),
    ({"Kv": "fast"}, "is a number"),
    ({"lead[1]": "nan"}, "within"),
    ({"robot.Kv": "1"}, "scope must be controller or plant"),
    ({"feedforward": "2"}, "its own option"),
    ({"plant.Kv": "80"}, "no such parameter"),
])
def test_a_wrong_parameter_is_named_before_the_run(folder, params, message):
    with pytest.raises(UserError, match=message.replace("[", r"\[").replace("]", r"\]").replace(".", r"\.")):
        cosimulate(folder=folder, stop_time=0.01, params=params)


def test_cli_param(capsys):
    assert main(["cosim", "--param", "Kv=80", "--param", "plant.T_v=0.002", "--json"]) == 0
    assert "max_tcp_error_m" in capsys.readouterr().out
    assert main(["cosim", "--param", "Kv"]) == 2  # a user error
    assert "NAME=VALUE" in capsys.readouterr().err
