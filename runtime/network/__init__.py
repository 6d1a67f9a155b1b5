"""seqplan on the network: MQTT drivers for controllers and devices, and the engine on a broker."""
