"""An Ethernet Server client written here from docs/nx100-ethernet-server.md alone (standard
library only, none of the project's code) driving `cellctl emulate --protocol es`: the start
request and banner, RSTATS, SVON, RPOSC, MOVL, a refused START with its interpreter message, and
the close after an unknown command."""

import json
import re
import socket
import subprocess
import time


class Es:
    def __init__(self, addr):
        self.s = socket.create_connection(addr, timeout=3)
        self.buf = b""

    def _fill(self):
        chunk = self.s.recv(4096)
        if not chunk:
            raise EOFError("closed")
        self.buf += chunk

    def line_crlf(self):
        while b"\r\n" not in self.buf:
            self._fill()
        line, self.buf = self.buf.split(b"\r\n", 1)
        return line.decode()

    def answer(self):
        # §5: 0000 / ERROR / OK: / NG: end in CR LF, data ends in CR.
        while len(self.buf) < 4 and b"\r" not in self.buf:
            self._fill()
        if self.buf[:4] in (b"0000", b"ERRO", b"OK: ", b"NG: ") or self.buf[:3] in (b"OK:", b"NG:"):
            return self.line_crlf()
        while b"\r" not in self.buf:
            self._fill()
        data, self.buf = self.buf.split(b"\r", 1)
        return data.decode()

    def command(self, name, data=None):
        size = 0 if data is None else len(data) + 1  # the CR counts
        self.s.sendall(f"HOSTCTRL_REQUEST {name} {size}\r\n".encode())
        ok = self.answer()
        if not ok.startswith("OK"):
            return ok
        assert ok.split(":", 1)[1].strip() == name, ok
        if data is not None:
            self.s.sendall(data.encode() + b"\r")
        return self.answer()


def test_an_independent_client_drives_the_emulator(cellctl_bin):
    p = subprocess.Popen([cellctl_bin, "emulate", "--protocol", "es", "--port", "0", "--file-port", "0",
                          "--es-port", "0", "--time-scale", "20", "--duration-s", "30"],
                         stdout=subprocess.PIPE, text=True)
    try:
        first = p.stdout.readline()
        m = re.search(r"es-server (\S+):(\d+)", first)
        assert m, first
        c = Es((m.group(1), int(m.group(2))))
        c.s.sendall(b"CONNECT Robot_access Keep-Alive:-1\r\n")
        banner = c.line_crlf()
        assert banner.startswith("OK: NX Information Server"), banner
        d1, d2 = (int(x) for x in c.command("RSTATS").split(","))
        assert d1 & 0x40 and d1 & 0x80, (d1, d2)  # play, command remote
        assert not d2 & 0x40  # servo off
        assert c.command("SVON", "1") == "0000"
        d1, d2 = (int(x) for x in c.command("RSTATS").split(","))
        assert d2 & 0x40  # servo on
        pose = [float(x) for x in c.command("RPOSC", "0,0").split(",")]
        assert len(pose) == 8
        x, y, z = pose[0] + 20.0, pose[1], pose[2] - 30.0
        fields = f"0,100.0,0,{x:.3f},{y:.3f},{z:.3f},{pose[3]:.4f},{pose[4]:.4f},{pose[5]:.4f},0,0,0,0,0,0,0,0"
        assert len(fields.split(",")) == 17
        assert c.command("MOVL", fields) == "0000"
        t0 = time.time()
        while int(c.command("RSTATS").split(",")[0]) & 0x08:  # running
            assert time.time() - t0 < 10
            time.sleep(0.01)
        after = [float(v) for v in c.command("RPOSC", "0,0").split(",")]
        assert abs(after[0] - x) < 1e-3 and abs(after[2] - z) < 1e-3, after
        assert c.command("START", "NOSUCHJ") == "ERROR: START is not successful(4040)."
        assert c.command("WRITE").startswith("NG:")
        try:
            c._fill()
            closed = False
        except (EOFError, ConnectionResetError):
            closed = True
        assert closed
    finally:
        p.kill()
        p.wait()


class Strict:
    """A client that reads the way clients written for real controllers read: one ``recv`` per
    protocol step (the banner, the ``OK:`` to a header, the answer), keeping nothing between steps:
    each ``recv`` must hold exactly that step's bytes."""

    def __init__(self, addr, keep_alive):
        self.s = socket.create_connection(addr, timeout=3)
        ka = f" Keep-Alive:{keep_alive}" if keep_alive is not None else ""
        self.s.sendall(f"CONNECT Robot_access{ka}\r\n".encode())
        self.banner = self.step()

    def step(self):
        return self.s.recv(4096).decode()

    def command(self, name, data=None):
        size = 0 if data is None else len(data) + 1
        self.s.sendall(f"HOSTCTRL_REQUEST {name} {size}\r\n".encode())
        ok = self.step()
        assert ok == f"OK: {name}\r\n", f"{name}: the OK step read {ok!r}"
        if data is not None:
            self.s.sendall(data.encode() + b"\r")
        return self.step()


def _emulator(cellctl_bin, *extra):
    p = subprocess.Popen([cellctl_bin, "emulate", "--protocol", "es", "--port", "0", "--file-port", "0",
                          "--es-port", "0", "--duration-s", "30", *extra],
                         stdout=subprocess.PIPE, text=True)
    first = p.stdout.readline()
    m = re.search(r"es-server (\S+):(\d+)", first)
    assert m, first
    return p, (m.group(1), int(m.group(2)))


def test_a_strict_one_recv_per_step_client_reads_each_step_whole(cellctl_bin):
    """The `OK:` line and the answer are separate segments, on a Keep-Alive session and on
    one-command connections, with the default processing times and with 5 ms. (With 0 ms the
    answer is still its own write, but it can reach the client's buffer with its `OK:`.)"""
    for extra in ([], ["--es-delay-ms", "5"]):
        p, addr = _emulator(cellctl_bin, *extra)
        try:
            c = Strict(addr, -1)
            assert c.banner.startswith("OK: NX Information Server") and c.banner.endswith("\r\n"), c.banner
            status = c.command("RSTATS")
            assert re.fullmatch(r"\d+,\d+\r", status), (extra, status)
            assert c.command("HOLD", "1") == "0000\r\n", extra
            assert int(c.command("RSTATS").split(",")[1]) & 0x08, extra  # hold by command (data2 bit 3)
            assert c.command("HOLD", "0") == "0000\r\n", extra
            assert not int(c.command("RSTATS").split(",")[1]) & 0x08, extra
            assert c.command("SVON", "1") == "0000\r\n", extra
            pose = c.command("RPOSC", "0,0")
            assert pose.endswith("\r") and len(pose.split(",")) == 8, (extra, pose)
            c.s.close()
            # Without Keep-Alive: one command per connection, closed after its answer.
            for _ in range(3):
                c = Strict(addr, None)
                assert re.fullmatch(r"\d+,\d+\r", c.command("RSTATS")), extra
                assert c.s.recv(16) == b"", "the server closes after the one command"
                c.s.close()
            # The project's own client on the same emulator, in the same run.
            url = f"es://{addr[0]}:{addr[1]}"
            out = subprocess.run([cellctl_bin, "robot", "--robot", url, "--json", "status"],
                                 capture_output=True, text=True, timeout=30)
            assert out.returncode == 0, out.stderr
            assert json.loads(out.stdout)["servo_on"] is True, out.stdout  # SVON 1 above
        finally:
            p.terminate()
            p.wait(timeout=10)
