"""A real Mosquitto for the network tests, on a free loopback port, with a configuration
made for the test: users with passwords, the project's own ACL (`examples/mosquitto/acl`),
TLS with certificates made for the test, and retained messages kept across a restart.

`make setup` installs Mosquitto (Debian's package) when it is missing. The broker's log
(its standard error) is read by a thread, so a test can wait for a line ("Denied PUBLISH")
instead of sleeping.
"""

from __future__ import annotations

import shutil
import socket
import subprocess
import threading
import time
from collections.abc import Mapping
from pathlib import Path

from certificates import Authority

ROOT = Path(__file__).resolve().parent.parent
ACL = ROOT / "examples" / "mosquitto" / "acl"
START_TIMEOUT = 10.0
PASSWORD = "s3cret-for-tests"

USERS = ("controller", "plant", "anna", "bob", "conveyor", "robot")
"""The controller, a simulated cell, two operators, two devices by resource name."""


def mosquitto_binary() -> str:
    found = shutil.which("mosquitto") or (
        "/usr/sbin/mosquitto" if Path("/usr/sbin/mosquitto").exists() else None
    )
    if found is None:
        raise RuntimeError("Mosquitto is not installed: run `make setup` (it installs it)")
    return found


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port: int = probe.getsockname()[1]
        return port


class Broker:
    """One Mosquitto; `start`, `stop` and `restart` (same port, same retained messages)."""

    def __init__(
        self,
        folder: Path,
        *,
        tls: bool = True,
        users: tuple[str, ...] = USERS,
        acl: bool = True,
        log_types: tuple[str, ...] = ("all",),
    ) -> None:
        self.folder = folder
        folder.mkdir(parents=True, exist_ok=True)
        self.port = free_port()
        self.tls = tls
        self.users = users
        self.log: list[str] = []
        self._changed = threading.Condition()
        self._process: subprocess.Popen[str] | None = None
        self.authority = Authority(folder / "certs") if tls else None
        passwords = folder / "passwd"
        passwords.write_text("")
        passwords.chmod(0o600)
        for user in users:
            subprocess.run(
                ["mosquitto_passwd", "-b", str(passwords), user, PASSWORD],
                check=True,
                capture_output=True,
            )
        lines = [
            "user root",
            "per_listener_settings false",
            "allow_anonymous false",
            f"password_file {passwords}",
            f"listener {self.port} 127.0.0.1",
            "persistence true",
            f"persistence_location {folder}/",
            "log_dest stderr",
            *(f"log_type {kind}" for kind in log_types),
            "max_queued_messages 10000",
            "set_tcp_nodelay true",
        ]
        if acl:
            lines.append(f"acl_file {ACL}")
        if self.authority is not None:
            server = self.authority.issue("server", "localhost", server=True)
            lines += [
                f"cafile {self.authority.ca}",
                f"certfile {server.cert}",
                f"keyfile {server.key}",
            ]
        self.config = folder / "mosquitto.conf"
        self.config.write_text("\n".join(lines) + "\n")

    def url(self, user: str = "controller", cell: str = "cell") -> str:
        """The address a client of `user` gives (`--plant`, `--mqtt`), password left out."""
        if self.authority is None:
            return f"mqtt://{user}@127.0.0.1:{self.port}/{cell}"
        return f"mqtts://{user}@127.0.0.1:{self.port}/{cell}?ca={self.authority.ca}"

    def start(self) -> None:
        self._process = subprocess.Popen(
            [mosquitto_binary(), "-c", str(self.config)],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        self._reader = threading.Thread(target=self._read, args=(self._process,), daemon=True)
        self._reader.start()
        self.wait_for("running", START_TIMEOUT, since=len(self.log))

    def _read(self, process: subprocess.Popen[str]) -> None:
        assert process.stdout is not None
        for line in process.stdout:
            with self._changed:
                self.log.append(line.rstrip())
                self._changed.notify_all()

    def wait_for(self, text: str, timeout: float, since: int = 0) -> str:
        """The first log line from `since` on that contains `text`, waiting up to `timeout`."""
        deadline = time.monotonic() + timeout
        with self._changed:
            while True:
                for line in self.log[since:]:
                    if text in line:
                        return line
                left = deadline - time.monotonic()
                if left <= 0:
                    raise AssertionError(f"Mosquitto never logged {text!r}: {self.log[-20:]}")
                self._changed.wait(left)

    def stop(self) -> None:
        self._end(kill=False)

    def kill(self) -> None:
        """As if the broker's machine lost power: no clean goodbye, nothing saved."""
        self._end(kill=True)

    def _end(self, *, kill: bool) -> None:
        process, self._process = self._process, None
        if process is None:
            return
        if kill:
            process.kill()
        else:
            process.terminate()
        process.wait(timeout=10)
        self._reader.join(timeout=10)
        if process.stdout is not None:
            process.stdout.close()

    def restart(self) -> None:
        self.stop()
        self.start()

    def subscriber(self, user: str, topic: str, *more: str) -> list[str]:
        """A `mosquitto_sub` command line for `user` on `topic`, over TLS (`more`: its other
        options, like `-C 1`)."""
        assert self.authority is not None
        return [
            "mosquitto_sub",
            "-h",
            "127.0.0.1",
            "-p",
            str(self.port),
            "-u",
            user,
            "-P",
            PASSWORD,
            "--cafile",
            str(self.authority.ca),
            "-t",
            topic,
            *more,
        ]

    def credentials(self) -> Mapping[str, str]:
        """The environment a seqplan process needs for its password."""
        return {"SEQPLAN_MQTT_PASSWORD": PASSWORD}
