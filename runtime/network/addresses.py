"""What the MQTT and OPC UA addresses share: a URL read once, every mistake bad input
located at the option it came from, saying what is wrong and what a right one looks like."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from urllib.parse import SplitResult, parse_qs, unquote, urlsplit

from seqplan.errors import Location, ModelErrors


@dataclass(frozen=True)
class Address:
    parts: SplitResult
    host: str
    port: int | None
    query: dict[str, str]
    """The options after `?`, each at its last value."""
    username: str | None
    password: str | None
    """From the address, else from the environment variable (only with a user)."""


def read_address(
    text: str,
    where: str,
    *,
    schemes: Iterable[str],
    what: str,
    expected: str,
    options: Iterable[str],
    password_env: str,
) -> tuple[Address, Callable[[str], ModelErrors]]:
    """`text` read as an address of one of `schemes`, with only `options`; and the maker of
    its errors (`bad(problem)`), for the checks each protocol adds."""

    def bad(problem: str) -> ModelErrors:
        return ModelErrors.single(
            f"{problem}; expected {expected}",
            Location(where, None, None, text, 1, max(1, len(text))),
        )

    parts = urlsplit(text)
    if parts.scheme not in tuple(schemes):
        raise bad(f"'{text}' is not {what}")
    try:
        port = parts.port
    except ValueError:
        raise bad("the port is not a number from 1 to 65535") from None
    if not parts.hostname:
        raise bad("no host")
    query = {k: v[-1] for k, v in parse_qs(parts.query).items()}
    known = sorted(options)
    unknown = sorted(set(query) - set(known))
    if unknown:
        raise bad(f"unknown option {unknown[0]!r} (known: {', '.join(known)})")
    user = unquote(parts.username) if parts.username else None
    password = unquote(parts.password) if parts.password else os.environ.get(password_env)
    found = Address(parts, parts.hostname, port, query, user, password if user else None)
    return found, bad


def check_files(address: Address, bad: Callable[[str], ModelErrors], names: Iterable[str]) -> None:
    """Each of the options `names` that is given names a file that exists."""
    for name in names:
        path = address.query.get(name)
        if path is not None and not os.path.isfile(path):
            raise bad(f"the {name} file {path} does not exist")
