# common: DDS RAII layer, QoS profiles, service skeleton, state store.
