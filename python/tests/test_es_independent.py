"""An Ethernet Server client written here from docs/nx100-ethernet-server.md alone (standard
library only, none of the project's code) driving `cellctl emulate --protocol es`: the start
request and banner, RSTATS, SVON, RPOSC, MOVL, a refused START with its interpreter message, and
the close after an unknown command."""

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
