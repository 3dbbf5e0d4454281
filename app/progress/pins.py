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


class NameLocked(WrongPin):
    """Too many wrong PINs for one name (from any address or machine): no PIN is checked
    for it until ``wait`` seconds have passed."""

    def __init__(self, wait: float) -> None:
        self.wait = wait
        super().__init__(
            f"too many wrong PINs for this name: wait {max(1, round(wait))} s and try again"
            " (or ask your instructor)"
        )


# PIN back-off per name, kept in the database (so it holds across addresses, worker
# processes and machines): a few wrong PINs are free (typos), then each further one makes
# the name wait twice as long, up to NAME_MAX_DELAY; the count is forgotten a day after the
# last wrong PIN, or at once after a right one or the instructor's reset.
NAME_FREE_TRIES = 5
NAME_FIRST_DELAY = 1.0
NAME_MAX_DELAY = 60.0
NAME_FORGET_AFTER = 24 * 3600.0


def name_delay(failures: int) -> float:
    """Seconds a name waits after its ``failures``-th wrong PIN in a row (0: none)."""
    if failures <= NAME_FREE_TRIES:
        return 0.0
    return min(NAME_FIRST_DELAY * 2.0 ** (failures - NAME_FREE_TRIES - 1), NAME_MAX_DELAY)
