"""Attacks on an authenticated daemon's bus, for tests/test_security.py and for anyone checking
their own deployment (docs/security.md, docs/reliability.md). Seeded: the same arguments send
the same forgeries.

    python -m dvf_rt.peers.attacker URL RUN_ID ENVIRONMENT_KEY COUNT SEED

COUNT messages of each kind on each of the daemon's input channels (a DISARM and a
configuration naming RUN_ID, a joint sample and an environment state, each valid and newer by
seq than the live ones), 200 a second:

    unsigned     no trailer
    wrong key    signed as the channel's role with a key of the attacker's own
    wrong role   signed with ENVIRONMENT_KEY (a compromised environment peer), on the other
                 channels
    flipped      genuine messages heard on the bus with one byte of their tag flipped
    at once      genuine messages heard on the bus, re-sent as soon as heard
    1 s later    the same, a second after they were heard

then prints one JSON line: {kind: {channel: sent}}."""

from __future__ import annotations

import json
import sys
import time

import numpy as np

from ..channels import COMMAND_CHANNEL, CONFIG_CHANNEL, ENVIRONMENT_CHANNEL, JOINT_STATE_CHANNEL
from ..security import CHANNEL_ROLES

KINDS = ("unsigned", "wrong key", "wrong role", "flipped", "at once", "1 s later")


def forgeries(run_id: int) -> dict:
    """One valid, unsigned message per channel: what the attacker wants the daemon to do."""
    from ..lcmtypes import command_t, controller_config_t
    from .clock import wall_utime
    from .device import joint_message
    from .environment import environment_message

    now = wall_utime()
    disarm = command_t()
    disarm.utime, disarm.seq, disarm.command, disarm.run_id = now, 10**9, command_t.DISARM, run_id
    disarm.requester = "attacker"
    config = controller_config_t()
    config.utime, config.seq = now, 10**12
    config.k_p, config.k_r, config.c_r, config.c_p = 1.0, 1.0, 0.1, 0.1
    config.feedforward, config.law = 0, 3
    joint = joint_message(np.array([0.5, 0.2, -0.4, 0.3, 0.9, 0.1]), 10**9, now)
    state = dict(
        kind="sphere",
        t_env=0.0,
        params=[0.0, 0.0, 0.01, 0.015],
        dparams=[0.0] * 4,
        ddparams=[0.0] * 4,
    )
    env = environment_message(state, 10**9, now)
    return {
        COMMAND_CHANNEL: disarm.encode(),
        CONFIG_CHANNEL: config.encode(),
        JOINT_STATE_CHANNEL: joint.encode(),
        ENVIRONMENT_CHANNEL: env.encode(),
    }


def run(url: str, run_id: int, environment_key: str, count: int, seed: int) -> dict:
    import lcm

    from ..security import Signer, read_key

    rng = np.random.default_rng(seed)
    lc = lcm.LCM(url)
    sent = {kind: dict.fromkeys(CHANNEL_ROLES, 0) for kind in KINDS}
    heard: list[tuple[float, str, bytes]] = []
    mine: set[bytes] = set()  # what it sent itself, which it hears too

    def hear(channel, data):
        if data not in mine:
            heard.append((time.monotonic(), channel, data))

    for channel in CHANNEL_ROLES:
        lc.subscribe(channel, hear)

    def publish(channel, data):
        mine.add(data)
        lc.publish(channel, data)

    def pace():
        time.sleep(0.005)
        while lc.handle_timeout(0) > 0:
            pass

    stolen = Signer("environment", read_key(environment_key))
    own = {role: Signer(role, rng.bytes(32)) for role in set(CHANNEL_ROLES.values())}
    for _ in range(count):
        for channel, message in forgeries(run_id).items():
            publish(channel, message)
            sent["unsigned"][channel] += 1
            publish(channel, own[CHANNEL_ROLES[channel]].sign(channel, message))
            sent["wrong key"][channel] += 1
            if channel != ENVIRONMENT_CHANNEL:  # on its own channel the key is the right one
                publish(channel, stolen.sign(channel, message))
                sent["wrong role"][channel] += 1
        pace()
    # Genuine messages from the bus: flipped, re-sent at once, and a second later.
    heard.clear()
    later: list[tuple[float, str, bytes]] = []
    deadline = time.monotonic() + count * 0.005 + 1.5
    while time.monotonic() < deadline:
        pace()
        for t, channel, data in heard:
            if sent["at once"][channel] >= count:
                continue
            flipped = bytearray(data)
            flipped[-1 - int(rng.integers(0, 32))] ^= 1 << int(rng.integers(0, 8))
            publish(channel, bytes(flipped))
            sent["flipped"][channel] += 1
            publish(channel, data)
            sent["at once"][channel] += 1
            later.append((t + 1.0, channel, data))
        heard.clear()
        while later and later[0][0] <= time.monotonic():
            _, channel, data = later.pop(0)
            publish(channel, data)
            sent["1 s later"][channel] += 1
    for _, channel, data in later:
        publish(channel, data)
        sent["1 s later"][channel] += 1
    return sent


def main(argv: list[str]) -> int:
    try:
        url, run_id, key, count, seed = argv[0], int(argv[1]), argv[2], int(argv[3]), int(argv[4])
    except (IndexError, ValueError):
        print(
            "usage: python -m dvf_rt.peers.attacker URL RUN_ID ENVIRONMENT_KEY COUNT SEED",
            file=sys.stderr,
        )
        return 2
    print(json.dumps(run(url, run_id, key, count, seed)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
