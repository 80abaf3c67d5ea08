"""A released assignment in a real JupyterLab server, headless, as a student uses it.

:func:`check_in_lab` releases an assignment into a scratch folder, starts ``jupyter lab`` on a
free local port with a token, checks that the JupyterLab page is served, opens the notebook
through the server's contents API, types the answers in (saved back through the same API, as
the editor does), starts a kernel session and runs every code cell over the kernel's websocket,
the way the "Run All" button does. It stops the server at the end. The report lists each cell:
the given code and the visible checks must all run without an error.
"""

from __future__ import annotations

import asyncio
import json
import secrets
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
import uuid
from dataclasses import dataclass, field
from pathlib import Path

from .answers import answered
from .course import HomeworkError, assignment, cell_meta
from .release import release

START_TIMEOUT = 60.0      # [s] for the server to answer
CELL_TIMEOUT = 600.0      # [s] per cell


@dataclass
class CellRun:
    cell_id: str
    kind: str           # "given", "answer" or "test"
    status: str         # "ok" or "error"
    error: str = ""


@dataclass
class LabReport:
    assignment: str
    page_served: bool
    cells: list[CellRun] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return self.page_served and bool(self.cells) and all(c.status == "ok" for c in self.cells)

    def summary(self) -> str:
        lines = [f"{self.assignment} in JupyterLab: page served {self.page_served}"]
        lines += [f"  {c.kind:6s} {c.cell_id:24s} {c.status}" + (f"  {c.error}" if c.error else "")
                  for c in self.cells]
        lines.append("PASSED: every given cell and visible check ran" if self.passed else "FAILED")
        return "\n".join(lines)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class _Server:
    """``jupyter lab`` on localhost, started and stopped with the context."""

    def __init__(self, root: Path):
        self.root, self.port, self.token = root, _free_port(), secrets.token_hex(16)
        self.base = f"http://127.0.0.1:{self.port}"

    def __enter__(self) -> _Server:
        self._log = open(self.root.parent / "lab.log", "w")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "jupyterlab", "--no-browser", f"--port={self.port}", "--ip=127.0.0.1",
             f"--IdentityProvider.token={self.token}", f"--ServerApp.root_dir={self.root}",
             "--ServerApp.open_browser=False", "--allow-root", "--LabApp.news_url=",
             "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate"],
            stdout=self._log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + START_TIMEOUT
        while True:
            try:
                self.get("/api/status")
                return self
            except OSError:
                if self.proc.poll() is not None or time.monotonic() > deadline:
                    self.__exit__()
                    tail = (self.root.parent / "lab.log").read_text().strip().splitlines()[-3:]
                    raise HomeworkError(f"jupyter lab did not start within {START_TIMEOUT:g} s; its log "
                                        f"ends: {' / '.join(tail)}") from None
                time.sleep(0.3)

    def __exit__(self, *exc) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        self._log.close()

    def request(self, method: str, path: str, body=None):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.base + path, data=data, method=method,
                                     headers={"Authorization": f"token {self.token}",
                                              "Content-Type": "application/json"})
        with urllib.request.urlopen(req, timeout=30) as resp:
            return resp.status, resp.read()

    def get(self, path: str):
        return self.request("GET", path)


def _message(code: str, session: str) -> dict:
    return {"header": {"msg_id": uuid.uuid4().hex, "username": "student", "session": session,
                       "msg_type": "execute_request", "version": "5.3"},
            "parent_header": {}, "metadata": {}, "channel": "shell", "buffers": [],
            "content": {"code": code, "silent": False, "store_history": True, "user_expressions": {},
                        "allow_stdin": False, "stop_on_error": False}}


async def _run_cells(url: str, cells: list[tuple[str, str, str]]) -> list[CellRun]:
    from tornado.websocket import websocket_connect

    ws = await websocket_connect(url)
    session, runs = uuid.uuid4().hex, []
    try:
        for cell_id, kind, code in cells:
            msg = _message(code, session)
            await ws.write_message(json.dumps(msg))
            while True:
                raw = await asyncio.wait_for(ws.read_message(), CELL_TIMEOUT)
                if raw is None:
                    raise HomeworkError("the kernel's websocket closed")
                reply = json.loads(raw)
                if reply.get("parent_header", {}).get("msg_id") != msg["header"]["msg_id"]:
                    continue
                if reply.get("channel") == "shell" and reply["header"]["msg_type"] == "execute_reply":
                    content = reply["content"]
                    ok = content["status"] == "ok"
                    error = "" if ok else f"{content.get('ename')}: {content.get('evalue')}"
                    runs.append(CellRun(cell_id, kind, "ok" if ok else "error", error))
                    break
    finally:
        ws.close()
    return runs


def _kind(cell) -> str:
    meta = cell_meta(cell)
    return "test" if meta.get("grade") else "answer" if meta.get("solution") else "given"


def check_in_lab(name: str = "01_centroidal_momentum") -> LabReport:
    """Release ``name``, open it in a headless JupyterLab server, answer it, run all its cells
    there, and report (module docstring)."""
    item = assignment(name)
    with tempfile.TemporaryDirectory(prefix="wholebody-lab-") as scratch:
        root = Path(scratch) / "student"
        notebook = release(root, [name])[0]
        rel = notebook.relative_to(root).as_posix()
        with _Server(root) as server:
            status, page = server.get("/lab")
            served = status == 200 and b"JupyterLab" in page
            _, body = server.get(f"/api/contents/{rel}?content=1")
            opened = json.loads(body)
            if opened.get("type") != "notebook":
                raise HomeworkError(f"JupyterLab did not open {rel} as a notebook")
            nb = answered(notebook, item)
            server.request("PUT", f"/api/contents/{rel}",
                           {"type": "notebook", "format": "json", "content": nb})
            _, body = server.request("POST", "/api/sessions", {"path": rel, "type": "notebook", "name": "",
                                                                  "kernel": {"name": "python3"}})
            kernel = json.loads(body)["kernel"]["id"]
            _, body = server.get(f"/api/contents/{rel}?content=1")
            saved = json.loads(body)["content"]["cells"]
            cells = [(cell_meta(c).get("grade_id", "?"), _kind(c), "".join(c["source"]))
                     for c in saved if c["cell_type"] == "code"]
            url = f"ws://127.0.0.1:{server.port}/api/kernels/{kernel}/channels?token={server.token}"
            runs = asyncio.run(_run_cells(url, cells))
            server.request("DELETE", f"/api/kernels/{kernel}")
    return LabReport(name, served, runs)
