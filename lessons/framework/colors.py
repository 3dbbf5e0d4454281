"""The named colours lessons draw with (RGB, each channel in [0, 1]), in one place.

A lesson's text names what it draws by colour ("the green ν", "the red ghost");
``tests/test_colour_words.py`` checks that each colour word is the nearest named colour of
something drawn. Using these names keeps the same word the same colour across lessons.
"""

from __future__ import annotations

from jacobian_tutor.lessons.types import Color

GREEN: Color = (0.1, 0.6, 0.2)
RED: Color = (0.85, 0.2, 0.2)
ORANGE: Color = (0.95, 0.55, 0.1)
GREY: Color = (0.45, 0.45, 0.45)
PURPLE: Color = (0.6, 0.3, 0.8)
BLUE: Color = (0.2, 0.5, 0.9)
