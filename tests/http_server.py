#!/usr/bin/env python3
"""A small test server for report delivery: it records every request it
receives and can be told to fail.

    http_server.py --port-file F --log L [--port N | --fd FD] [--plan PLAN]
                   [--cert C --key K] [--lifetime S]

It listens on 127.0.0.1 only (port N, or a free one, or the bound socket it
inherited as FD: a test that kept the port reserved while the server was
"down"), writes the port to F once it listens, and stops by itself after
--lifetime seconds (default 120).  Every request
is appended to L as one JSON line:
    {"t": unix time, "path", "key": Idempotency-Key, "auth": Authorization,
     "len": body bytes, "json_ok": bool, "status": what was answered,
     "stored": bool (a new report stored), "dup": bool (key already stored)}

PLAN: comma-separated responses for successive POSTs, then 201 for ever:
    ok        store the report, 201 (200 for a key already stored)
    NNN       answer status NNN without storing (e.g. 400, 503)
    NNN:ra=S  the same with "Retry-After: S"
    slow:S    store the report, then wait S seconds before answering 201
    NNN:ra=S:after=D  as NNN:ra=S, answered D seconds after the request came
                      (Retry-After counts from the answer)
A report is stored once per Idempotency-Key: a repeated key is answered 200
and recorded with "dup": true, as a server honouring the key would."""
import argparse
import json
import socket
import ssl
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


class State:
    def __init__(self, plan, log):
        self.plan = [p for p in plan.split(",") if p] if plan else []
        self.log = log
        self.keys = set()
        self.lock = threading.Lock()

    def next_action(self):
        with self.lock:
            return self.plan.pop(0) if self.plan else "ok"

    def record(self, entry):
        with self.lock, open(self.log, "a") as f:
            f.write(json.dumps(entry) + "\n")


def make_handler(state):
    class Handler(BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"

        def log_message(self, fmt, *args):  # quiet: the log file is the record
            pass

        def answer(self, status, body, headers=()):
            data = body.encode()
            self.send_response(status)
            for k, v in headers:
                self.send_header(k, v)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            try:
                self.wfile.write(data)
            except (BrokenPipeError, ConnectionResetError):
                pass

        def do_POST(self):
            n = int(self.headers.get("Content-Length", "0"))
            body = self.rfile.read(n)
            key = self.headers.get("Idempotency-Key")
            try:
                json.loads(body)
                json_ok = True
            except ValueError:
                json_ok = False
            action = self.next_action_for()
            entry = {"t": time.time(), "path": self.path, "key": key,
                     "auth": self.headers.get("Authorization"), "len": n,
                     "json_ok": json_ok, "stored": False, "dup": False,
                     "content_type": self.headers.get("Content-Type")}
            kind, _, arg = action.partition(":")
            opts = dict(o.split("=", 1) for o in arg.split(":") if "=" in o)
            if kind in ("ok", "slow"):
                with state.lock:
                    dup = key in state.keys
                    state.keys.add(key)
                entry.update(stored=not dup, dup=dup, status=200 if dup else 201)
                state.record(entry)
                if kind == "slow":
                    time.sleep(float(arg))
                self.answer(entry["status"], '{"stored": %s}' % ("false" if dup else "true"))
                return
            status = int(kind)
            headers = []
            if "ra" in opts:
                headers.append(("Retry-After", opts["ra"]))
            if "after" in opts:
                time.sleep(float(opts["after"]))
            entry["status"] = status
            entry["t_answer"] = time.time()
            state.record(entry)
            self.answer(status, '{"error": "told to fail with %d"}' % status, headers)

        def next_action_for(self):
            return state.next_action()

    return Handler


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--port", type=int, default=0)
    ap.add_argument("--fd", type=int)
    ap.add_argument("--port-file", required=True)
    ap.add_argument("--log", required=True)
    ap.add_argument("--plan", default="")
    ap.add_argument("--cert")
    ap.add_argument("--key")
    ap.add_argument("--lifetime", type=float, default=120.0)
    a = ap.parse_args()
    state = State(a.plan, a.log)
    if a.fd is not None:
        srv = ThreadingHTTPServer(("127.0.0.1", 0), make_handler(state), bind_and_activate=False)
        srv.socket.close()
        srv.socket = socket.socket(fileno=a.fd)
        srv.server_address = srv.socket.getsockname()
        srv.server_activate()
    else:
        srv = ThreadingHTTPServer(("127.0.0.1", a.port), make_handler(state))
    srv.daemon_threads = True
    if a.cert:
        ctx = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
        ctx.load_cert_chain(a.cert, a.key)
        srv.socket = ctx.wrap_socket(srv.socket, server_side=True)
    with open(a.port_file + ".tmp", "w") as f:
        f.write(str(srv.server_address[1]))
    import os
    os.replace(a.port_file + ".tmp", a.port_file)
    threading.Timer(a.lifetime, srv.shutdown).start()
    srv.serve_forever()


if __name__ == "__main__":
    main()
