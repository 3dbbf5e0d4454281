"""A lesson slider's number box shows the step's decimals: viser sizes the box from every
number the slider is built with, so a value with float noise (29.999999999999996) made
velocity-control's θ̇1 box show "30.0000000"."""

from __future__ import annotations

import viser
from hypothesis import given
from hypothesis import strategies as st

from jacobian_tutor.app.controls import decimals, slider_numbers


def test_decimals_ignore_float_noise():
    """0.1 + 0.2 needs one decimal, 0.05 two, 30 none, a third the most (7)."""
    assert decimals(0.1 + 0.2) == 1 and decimals(0.05) == 2 and decimals(30.0) == 0
    assert decimals(29.999999999999996) == 0 and decimals(1 / 3) == 7


def test_a_noisy_value_gives_a_box_at_the_steps_precision():
    """Built with the cleaned numbers, viser's slider has the step's precision (1 decimal)."""
    lo, hi, value = slider_numbers(-50.0, 50.0, 0.1, 29.999999999999996)
    assert (lo, hi, value) == (-50.0, 50.0, 30.0)
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        handle = server.gui.add_slider("θ̇1", min=lo, max=hi, step=0.1, initial_value=value)
        assert handle._impl.props.precision == 1
        noisy = server.gui.add_slider(
            "raw", min=-50.0, max=50.0, step=0.1, initial_value=29.999999999999996
        )
        assert noisy._impl.props.precision == 7  # what the app used to send
    finally:
        server.stop()


@given(
    st.floats(-100, 100),
    st.floats(0.1, 100),
    st.sampled_from([1.0, 0.5, 0.1, 0.05, 0.01, 0.001]),
    st.floats(-1000, 1000),
)
def test_slider_numbers_stay_inside_and_never_show_minus_zero(lo, span, step, value):
    """The value lies within the ends, has no more decimals than the step and the ends,
    and is never -0.0."""
    lo2, hi2, v = slider_numbers(lo, lo + span, step, min(max(value, lo), lo + span))
    assert lo2 <= v <= hi2
    assert decimals(v) <= max(decimals(step), decimals(lo2), decimals(hi2))
    assert str(v) != "-0.0"


def test_a_value_the_lesson_sets_is_shown_at_the_boxs_decimals():
    """A lesson value of -1e-6 on a slider of step 0.0001 reaches the box as 0.0, not the
    -0.0000 the issue saw; 29.999999999999996 on a step 0.1 as 30.0."""
    from jacobian_tutor.app.controls import ControlWidgets
    from jacobian_tutor.lessons.framework.controls import Slider

    class Sink:
        def control(self, name, value):
            pass

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        fine = Slider("lam", "λ", group="g", min=-1.0, max=1.0, step=0.0001, value=0.5)
        coarse = Slider("w", "θ̇1", group="g", min=-50.0, max=50.0, step=0.1, value=1.0)
        widgets = ControlWidgets(server.gui, [fine, coarse], Sink(), order=0.0)
        fine2 = Slider("lam", "λ", group="g", min=-1.0, max=1.0, step=0.0001, value=-1e-6)
        coarse2 = Slider(
            "w", "θ̇1", group="g", min=-50.0, max=50.0, step=0.1, value=29.999999999999996
        )
        widgets.sync([fine2, coarse2])
        assert str(widgets.handles["lam"].value) == "0.0"
        assert widgets.handles["w"].value == 30.0
    finally:
        server.stop()
