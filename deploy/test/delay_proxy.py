#!/usr/bin/env python3
"""delay_proxy.py LISTEN_HOST:PORT TARGET_HOST:PORT --delay-ms D --jitter-ms J [--seed S]

A TCP relay that delays every chunk of bytes, in each direction, by D +- J milliseconds (uniform),
keeping the byte order of each direction: what netem's `delay D J` does to a link, for kernels that
have no netem qdisc (sch_netem is not built into this machine's kernel, so `tc qdisc ... netem`
fails with "Specified qdisc kind is unknown"). Loss is not emulated: above TCP a lost segment is
only a late one, and the retransmission delay is a kernel matter.

Used by deploy/test/netns-cluster.sh, which runs one proxy inside each worker's network namespace in
front of that worker, so the coordinator's calls cross "a cloud region" of latency. Exits on SIGTERM.
"""
import argparse
import asyncio
import random
import signal
import time


def parse_addr(text, field):
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit():
        raise SystemExit(f"delay_proxy: {field} must be HOST:PORT, got '{text}'")
    return host, int(port)


async def pump(reader, writer, delay_s, jitter_s, rng):
    """Copies reader -> writer; a chunk read at t leaves at max(t + delay + jitter, previous)."""
    queue = asyncio.Queue()

    async def deliver():
        while True:
            due, data = await queue.get()
            if data is None:
                break
            wait = due - time.monotonic()
            if wait > 0:
                await asyncio.sleep(wait)
            writer.write(data)
            await writer.drain()
        writer.close()

    sender = asyncio.create_task(deliver())
    last_due = 0.0
    try:
        while True:
            data = await reader.read(65536)
            if not data:
                break
            due = time.monotonic() + delay_s + rng.uniform(-jitter_s, jitter_s)
            last_due = max(last_due, due)  # in order, as one TCP stream must be
            queue.put_nowait((last_due, data))
    except (ConnectionError, OSError):
        pass
    queue.put_nowait((0.0, None))
    try:
        await sender
    except (ConnectionError, OSError):
        pass


async def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[2])
    p.add_argument("listen")
    p.add_argument("target")
    p.add_argument("--delay-ms", type=float, default=0.0)
    p.add_argument("--jitter-ms", type=float, default=0.0)
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args()
    if args.delay_ms < 0 or args.jitter_ms < 0 or args.jitter_ms > args.delay_ms:
        raise SystemExit(f"delay_proxy: need 0 <= --jitter-ms ({args.jitter_ms}) <= --delay-ms ({args.delay_ms})")
    lhost, lport = parse_addr(args.listen, "LISTEN")
    thost, tport = parse_addr(args.target, "TARGET")
    rng = random.Random(args.seed)
    delay_s, jitter_s = args.delay_ms / 1000.0, args.jitter_ms / 1000.0

    async def on_client(creader, cwriter):
        try:
            treader, twriter = await asyncio.open_connection(thost, tport)
        except OSError:
            cwriter.close()
            return
        await asyncio.gather(pump(creader, twriter, delay_s, jitter_s, rng),
                             pump(treader, cwriter, delay_s, jitter_s, rng))

    server = await asyncio.start_server(on_client, lhost, lport)
    stop = asyncio.get_running_loop().create_future()
    for sig in (signal.SIGTERM, signal.SIGINT):
        asyncio.get_running_loop().add_signal_handler(sig, stop.set_result, None)
    print(f"delay_proxy {args.listen} -> {args.target} delay {args.delay_ms} +- {args.jitter_ms} ms", flush=True)
    async with server:
        await stop


if __name__ == "__main__":
    asyncio.run(main())
