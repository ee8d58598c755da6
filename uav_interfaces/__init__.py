"""The interface layer: the topic contract, QoS, message codecs, plan signing and lock-step, shared by the nodes."""
