#!/usr/bin/env python3
"""A stand-in for `coplan lsp` in the Neovim client test: answers initialize and shutdown over
stdio and appends each message it receives, as one JSON line, to the log file named by argv[1]."""
import json
import sys


def read_message(stream):
    length = None
    while True:
        line = stream.readline()
        if not line:
            return None
        line = line.strip()
        if not line:
            break
        name, _, value = line.decode("ascii").partition(":")
        if name.lower() == "content-length":
            length = int(value)
    if length is None:
        return None
    return json.loads(stream.read(length))


def send(stream, message):
    body = json.dumps(message).encode("utf-8")
    stream.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
    stream.flush()


def main():
    log_path = sys.argv[1]
    stdin, stdout = sys.stdin.buffer, sys.stdout.buffer
    while True:
        message = read_message(stdin)
        if message is None:
            return
        with open(log_path, "a", encoding="utf-8") as log:
            log.write(json.dumps(message) + "\n")
        method = message.get("method")
        if method == "initialize":
            send(stdout, {"jsonrpc": "2.0", "id": message["id"],
                          "result": {"capabilities": {"textDocumentSync": 1},
                                     "serverInfo": {"name": "fake-coplan"}}})
        elif method == "shutdown":
            send(stdout, {"jsonrpc": "2.0", "id": message["id"], "result": None})
        elif method == "exit":
            return
        elif "id" in message and method is not None:
            send(stdout, {"jsonrpc": "2.0", "id": message["id"], "result": None})


if __name__ == "__main__":
    main()
