"""A TCP relay with delay and loss, for the network-namespace fleet test
(the kernel here has no netem qdisc): `python relay.py LISTEN_HOST:PORT
TO_HOST:PORT --delay-ms D --loss P --seed S`.

Every chunk read on either side is written on the other `D` ms later, in
order. A TCP stream cannot lose bytes, so loss is what TCP makes of it: with
probability `P` a chunk is "lost" and arrives only after a retransmission,
`max(4 D, 20)` ms late, and everything behind it waits (head-of-line
blocking). On SIGTERM it prints one JSON line of what it carried to stdout."""

import asyncio
import json
import random
import signal
import sys
import time

STATS = {"connections": 0, "chunks": 0, "bytes": 0, "lost": 0}


# Bytes a direction holds in flight before it stops reading: what a TCP
# path holds (its window), so that a slow reader pushes back on the sender
# as it would through a real link, instead of the relay buffering without
# bound and the delay growing without bound.
WINDOW = 256 * 1024


async def pump(reader, writer, delay, loss, rng):
    """Copy one direction: each chunk released `delay` s after it was read
    (more when lost), never before the chunk ahead of it."""
    queue = asyncio.Queue()
    rto = max(4 * delay, 0.020)
    held = [0]
    room = asyncio.Event()
    room.set()

    async def release():
        while True:
            at, data = await queue.get()
            if data is None:
                break
            wait = at - time.monotonic()
            if wait > 0:
                await asyncio.sleep(wait)
            writer.write(data)
            await writer.drain()
            held[0] -= len(data)
            if held[0] < WINDOW:
                room.set()

    sender = asyncio.create_task(release())
    last = 0.0
    try:
        while True:
            await room.wait()
            data = await reader.read(65536)
            if not data:
                break
            held[0] += len(data)
            if held[0] >= WINDOW:
                room.clear()
            at = time.monotonic() + delay
            if rng.random() < loss:
                at += rto
                STATS["lost"] += 1
            last = max(last, at)
            STATS["chunks"] += 1
            STATS["bytes"] += len(data)
            queue.put_nowait((last, data))
    except (ConnectionError, OSError):
        pass
    queue.put_nowait((0.0, None))
    try:
        await sender
    except (ConnectionError, OSError):
        pass
    writer.close()


async def main(argv):
    listen, to = argv[0].rsplit(":", 1), argv[1].rsplit(":", 1)
    delay = float(argv[argv.index("--delay-ms") + 1]) / 1e3 if "--delay-ms" in argv else 0.0
    loss = float(argv[argv.index("--loss") + 1]) if "--loss" in argv else 0.0
    rng = random.Random(int(argv[argv.index("--seed") + 1]) if "--seed" in argv else 1)

    async def on_client(cr, cw):
        try:
            ur, uw = await asyncio.open_connection(to[0], int(to[1]))
        except OSError:
            cw.close()
            return
        STATS["connections"] += 1
        await asyncio.gather(pump(cr, uw, delay, loss, rng), pump(ur, cw, delay, loss, rng))

    server = await asyncio.start_server(on_client, listen[0], int(listen[1]))
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    loop.add_signal_handler(signal.SIGTERM, stop.set)
    loop.add_signal_handler(signal.SIGINT, stop.set)
    print(json.dumps({"listening": argv[0]}), flush=True)
    async with server:
        await stop.wait()
    print(json.dumps(STATS), flush=True)


if __name__ == "__main__":
    asyncio.run(main(sys.argv[1:]))
