"""Bad input gets a clear error naming the problem and the valid options."""

import re

import numpy as np
import pytest

import wholebody
from wholebody import kinematics as K
from wholebody.errors import DimensionError, ModelLoadError, NonFiniteError, UnknownNameError, positive_number
from wholebody.verify import inverse_dynamics


def test_unknown_robot_name_lists_available():
    with pytest.raises(UnknownNameError, match=r"unknown robot 'atlass'.*\[atlas, littledog\]"):
        wholebody.load_robot("atlass")


@pytest.mark.parametrize(("value", "allow_zero", "shown"), [
    (True, False, "True"), ("0.5", False, "'0.5'"), (None, True, "None"), ([1.0, 2.0], False, "[1.0, 2.0]"),
    (float("nan"), True, "nan"), (float("inf"), False, "inf"), (-1, True, "-1.0"), (0, False, "0.0")])
def test_a_number_that_must_be_positive_is_refused_with_its_name_unit_and_value(value, allow_zero, shown):
    relation = ">=" if allow_zero else ">"
    with pytest.raises(DimensionError, match=rf"^the step h must be a finite number {relation} 0 \[s\], "
                                             rf"got {re.escape(shown)}$"):
        positive_number(value, "the step h", DimensionError, allow_zero=allow_zero, unit="[s]")


def test_a_positive_number_is_returned_as_a_float():
    for value, allow_zero in ((2, False), (np.float64(0.25), False), (np.array(3.0), False), (0, True)):
        out = positive_number(value, "x", allow_zero=allow_zero)
        assert type(out) is float and out == float(value)


def test_missing_urdf_names_the_file(tmp_path):
    path = tmp_path / "nothere.urdf"
    with pytest.raises(ModelLoadError, match=f"'{path}' does not exist"):
        wholebody.load_robot(path)


def test_unparsable_urdf_names_file_and_reason(tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text('<robot name="b"><link name="a"/><joint name="j" type="revolute">'
                    '<parent link="a"/><child link="c"/><limit lower="0" upper="1"/></joint>'
                    '<link name="c"/></robot>')
    with pytest.raises(ModelLoadError) as err:
        wholebody.load_robot(str(path))
    message = str(err.value)
    assert str(path) in message
    assert "limit" in message.lower(), message  # urdfdom's reason: <limit> lacks effort


def test_not_xml_urdf(tmp_path):
    path = tmp_path / "garbage.urdf"
    path.write_text("this is not xml")
    with pytest.raises(ModelLoadError, match="could not parse"):
        wholebody.load_robot(path)


def test_urdf_path_loads(tmp_path, littledog):
    robot = wholebody.load_robot(littledog.source)  # the sidecar JSON is picked up
    assert robot.contact_points.keys() == littledog.contact_points.keys()


def test_unknown_frame_lists_frames(atlas):
    q = atlas.nominal_posture()
    with pytest.raises(UnknownNameError, match=r"unknown frame 'l_fot'.*Available frames: \[.*l_foot_sole"):
        K.point_position(atlas, q, "l_fot")


def test_unknown_contact_set_and_dof(atlas):
    with pytest.raises(UnknownNameError, match=r"unknown contact set 'feet'.*l_foot"):
        atlas.contact_set("feet")
    with pytest.raises(UnknownNameError, match=r"unknown DOF 'knee'.*l_leg_kny"):
        atlas.dof_index("knee")


def test_wrong_size_configuration(atlas):
    with pytest.raises(DimensionError, match=r"q has shape \(35,\), expected \(36,\) \(nq = 36"):
        K.com(atlas, np.zeros(35))
    with pytest.raises(DimensionError, match=r"v has shape \(3,\), expected \(36,\)"):
        K.centroidal_momentum(atlas, np.zeros(36), np.zeros(3))
    with pytest.raises(DimensionError, match=r"vdot has shape"):
        inverse_dynamics(atlas, np.zeros(36), np.zeros(36), np.zeros(30))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_state(atlas, bad):
    q = atlas.nominal_posture()
    q[7] = bad
    message = r"q contains NaN or inf at indices \[7\] \(DOFs \['back_bky'\]\)"
    with pytest.raises(NonFiniteError, match=message):
        K.com_jacobian(atlas, q)
    v = np.zeros(atlas.nv)
    v[0] = bad
    with pytest.raises(NonFiniteError, match=r"v contains NaN or inf at indices \[0\]"):
        K.centroidal_momentum_dq(atlas, atlas.nominal_posture(), v)
    with pytest.raises(NonFiniteError, match="dt must be finite"):
        K.integrate(atlas, atlas.nominal_posture(), np.zeros(atlas.nv), bad)


def test_bad_point_and_wrench(atlas):
    q = atlas.nominal_posture()
    with pytest.raises(DimensionError, match=r"point has shape \(2,\), expected \(3,\)"):
        K.point_jacobian(atlas, q, "l_foot", [0.0, 1.0])
    zero = np.zeros(atlas.nv)
    with pytest.raises(DimensionError, match=r"wrench at 'l_foot_toe_in' has shape \(4,\)"):
        inverse_dynamics(atlas, q, zero, zero, {"l_foot_toe_in": np.zeros(4)})
    with pytest.raises(UnknownNameError, match="unknown contact point or frame 'toe'"):
        inverse_dynamics(atlas, q, zero, zero, {"toe": np.zeros(3)})
    with pytest.raises(NonFiniteError, match="wrench at 'l_foot_toe_in' contains NaN"):
        inverse_dynamics(atlas, q, zero, zero, {"l_foot_toe_in": [0, np.nan, 0]})


@pytest.mark.parametrize("bound", [-0.01, float("nan"), float("inf"), True, "0.02"])
def test_a_gait_residual_bound_that_is_not_a_force_in_m_g_is_an_error(bound):
    from wholebody.scenarios import littledog_gaits as gaits
    from wholebody.trajopt.errors import TranscriptionError

    tr, x0 = gaits.build("walking_trot")
    for call in (lambda: gaits.plan(tr, x0, bound), lambda: gaits.hold_residual(tr, x0, bound)):
        with pytest.raises(TranscriptionError, match=r"residual_bound must be a finite number >= 0 \[m g\] "
                                                     r"\(0: not held\), got "):
            call()
