"""The controller side of `network_bench.py`: an engine on MODEL driving the devices at
PLANT (an MQTT or OPC UA address) for SECONDS, in real time, with nothing to plan (the
model's automatic transitions answer each reading). Passwords come from the environment,
as for `seqplan run`."""

from __future__ import annotations

import asyncio
import logging
import sys

import structlog

from seqplan.backends import with_guards
from seqplan.loader import load_model
from seqplan.tui.network import NetworkPlan, build_network_engine, plant_endpoint


def main(model_file: str, plant: str, seconds: float) -> None:
    structlog.configure(wrapper_class=structlog.make_filtering_bound_logger(logging.ERROR))
    model = with_guards(load_model(model_file))
    engine, _driver = build_network_engine(model, (), NetworkPlan(plant_endpoint(plant)))
    asyncio.run(engine.run(until=seconds))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]))
