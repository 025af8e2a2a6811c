#!/usr/bin/env python3
"""A tiny HTTP server for the files of one folder that honours Range requests (Python's
http.server does not), as object storage does, so that GDAL's /vsicurl/ can be tested
offline. It binds 127.0.0.1 on a port the OS picks, writes the port to PORT_FILE, and logs one
line per request to stdout: METHOD PATH STATUS RANGE BYTES (RANGE '-' when none was asked).

    range_server.py DIR PORT_FILE
"""
import http.server
import os
import re
import sys

root = os.path.realpath(sys.argv[1])


class Handler(http.server.BaseHTTPRequestHandler):
    protocol_version = "HTTP/1.1"  # keep-alive, as GDAL's curl expects of a real store

    def log_message(self, *args):  # the one line per request below is the log
        pass

    def _serve(self, body):
        path = os.path.realpath(os.path.join(root, self.path.split("?")[0].lstrip("/")))
        if not path.startswith(root + os.sep) or not os.path.isfile(path):
            self.send_response(404)
            self.send_header("Content-Length", "0")
            self.end_headers()
            print(f"{self.command} {self.path} 404 - 0", flush=True)
            return
        size = os.path.getsize(path)
        want = self.headers.get("Range")
        m = re.fullmatch(r"bytes=(\d*)-(\d*)", want or "")
        start, end = 0, size - 1
        if m and (m.group(1) or m.group(2)):
            if m.group(1):
                start = int(m.group(1))
                end = min(int(m.group(2)), size - 1) if m.group(2) else size - 1
            else:  # a suffix: the last N bytes
                start = max(0, size - int(m.group(2)))
            if start > end:
                self.send_response(416)
                self.send_header("Content-Range", f"bytes */{size}")
                self.send_header("Content-Length", "0")
                self.end_headers()
                print(f"{self.command} {self.path} 416 {want} 0", flush=True)
                return
            self.send_response(206)
            self.send_header("Content-Range", f"bytes {start}-{end}/{size}")
        else:
            self.send_response(200)
        self.send_header("Accept-Ranges", "bytes")
        self.send_header("Content-Length", str(end - start + 1))
        self.end_headers()
        sent = 0
        if body:
            with open(path, "rb") as f:
                f.seek(start)
                data = f.read(end - start + 1)
            self.wfile.write(data)
            sent = len(data)
        print(f"{self.command} {self.path} {206 if m and (m.group(1) or m.group(2)) else 200} "
              f"{want or '-'} {sent}", flush=True)

    def do_GET(self):
        self._serve(True)

    def do_HEAD(self):
        self._serve(False)


server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
with open(sys.argv[2] + ".tmp", "w") as f:
    f.write(str(server.server_address[1]))
os.replace(sys.argv[2] + ".tmp", sys.argv[2])
server.serve_forever()
