"""Fill in ``deploy/nginx.conf.template``: the listen address and the tutor backends.

Usage::

    python deploy/render_nginx_conf.py --listen 0.0.0.0:8080 \\
        --backend 127.0.0.1:8101 --backend 127.0.0.1:8102 > class/nginx.conf

Standard library only; ``render()`` is what the tests call.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from pathlib import Path

TEMPLATE = Path(__file__).with_name("nginx.conf.template")
_ADDRESS = re.compile(r"^(?:\[[0-9a-fA-F:.]+\]|[A-Za-z0-9.-]+):(\d{1,5})$")
_TIMEOUT = re.compile(r"^\d+[smhd]?$")
_NAME = re.compile(
    r"^(?=.{1,253}$)[A-Za-z0-9]([A-Za-z0-9-]{0,61}[A-Za-z0-9])?(\.[A-Za-z0-9]([A-Za-z0-9-]{0,61}[A-Za-z0-9])?)*$"
)
# Addresses typed into the browser (no name to rebind): IPv4, and IPv6 in brackets.
_ADDRESSES = ('"~^[0-9.]+$"', '"~^\\[[0-9A-Fa-f:.]+\\]$"')


def check_address(address: str) -> str:
    """``host:port`` (IPv6 in brackets) with a port in 1..65535; ``ValueError`` otherwise."""
    match = _ADDRESS.match(address)
    if match is None or not 1 <= int(match.group(1)) <= 65535:
        raise ValueError(f"expected HOST:PORT with a port in 1..65535, got {address!r}")
    return address


def render(
    listen: str,
    backends: Sequence[str],
    read_timeout: str = "120s",
    template: str | None = None,
    per_address: int = 16,
    server_names: Sequence[str] = (),
) -> str:
    """The nginx configuration for students at ``listen`` and these backend addresses;
    requests must name ``localhost``, an IP address or one of ``server_names``."""
    if not backends:
        raise ValueError("at least one backend is needed")
    if not _TIMEOUT.match(read_timeout):
        raise ValueError(f"expected an nginx time such as 3600s or 1h, got {read_timeout!r}")
    if not (isinstance(per_address, int) and 1 <= per_address <= 10_000):
        raise ValueError(f"expected 1..10000 connections per address, got {per_address!r}")
    for name in server_names:
        if not _NAME.match(name):
            raise ValueError(f"expected a host name such as class.example.org, got {name!r}")
    names = " ".join(["localhost", *server_names, *_ADDRESSES])
    text = template if template is not None else TEMPLATE.read_text(encoding="utf-8")
    servers = "\n".join(f"        server {check_address(b)};" for b in backends)
    for key, value in (
        ("LISTEN", check_address(listen)),
        ("SERVERS", servers),
        ("READ_TIMEOUT", read_timeout),
        ("PER_ADDRESS", str(per_address)),
        ("SERVER_NAMES", names),
    ):
        text = text.replace("{{" + key + "}}", value)
    left = re.findall(r"\{\{\w+\}\}", text)
    if left:
        raise ValueError(f"unfilled placeholders in the template: {sorted(set(left))}")
    return text


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--listen", default="127.0.0.1:8080", help="HOST:PORT students open")
    p.add_argument(
        "--backend",
        action="append",
        default=[],
        metavar="HOST:PORT",
        help="a tutor backend (repeat for each)",
    )
    p.add_argument("--read-timeout", default="120s", help="silent websocket lifetime (nginx time)")
    p.add_argument(
        "--server-name",
        action="append",
        default=[],
        metavar="NAME",
        help="a host name students open (repeat); addresses and localhost always pass",
    )
    p.add_argument(
        "--per-address",
        type=int,
        default=16,
        help="connections one address may hold at once (default 16; raise it for a NAT)",
    )
    p.add_argument("-o", "--output", help="write here instead of standard output")
    args = p.parse_args(argv)
    try:
        text = render(
            args.listen,
            args.backend,
            args.read_timeout,
            per_address=args.per_address,
            server_names=args.server_name,
        )
    except ValueError as exc:
        print(f"render_nginx_conf: error: {exc}", file=sys.stderr)
        return 2
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
