"""Students' PINs: checked for shape, stored only as salted PBKDF2-SHA256 hashes."""

from __future__ import annotations

import hashlib
import hmac
import secrets


class WrongPin(ValueError):
    """A returning student's name with another PIN."""


PIN_ROUNDS = 20_000  # PBKDF2-SHA256 iterations (a few ms): a stolen file is not a list of PINs


def clean_pin(pin: object) -> str:
    """A PIN: 4 to 8 digits (spaces ignored); ``ValueError`` otherwise."""
    if not isinstance(pin, str) or len(pin) > 64:
        raise ValueError("choose a PIN of 4 to 8 digits")
    digits = "".join(pin.split())
    if not (digits.isascii() and digits.isdigit() and 4 <= len(digits) <= 8):
        raise ValueError("choose a PIN of 4 to 8 digits (you will need it to come back)")
    return digits


def hash_pin(pin: str, salt: bytes | None = None) -> str:
    salt = secrets.token_bytes(16) if salt is None else salt
    digest = hashlib.pbkdf2_hmac("sha256", pin.encode(), salt, PIN_ROUNDS)
    return f"{salt.hex()}${digest.hex()}"


def pin_matches(pin: str, stored: str) -> bool:
    salt, _, _ = stored.partition("$")
    return hmac.compare_digest(hash_pin(pin, bytes.fromhex(salt)), stored)
