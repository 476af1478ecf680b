# --- hardening, the same in every phm unit (deploy/systemd/hardening.inc) ---------------------------
# Rated by `systemd-analyze security` in tests/ops. A phm service needs its state directory, its
# configuration (read-only), UDP on the loopback for DDS (AF_INET/AF_INET6; AF_NETLINK to list the
# interfaces, AF_UNIX for sd_notify and the journal) and nothing else: no capabilities, no devices,
# no other users' files, no kernel knobs. IPAddressAllow keeps DDS on the loopback even if a Cyclone
# config names another interface; a multi-host installation widens it in a drop-in.
NoNewPrivileges=yes
CapabilityBoundingSet=
AmbientCapabilities=
ProtectSystem=strict
ProtectHome=yes
PrivateTmp=yes
PrivateDevices=yes
PrivateUsers=yes
ProtectHostname=yes
ProtectClock=yes
ProtectKernelTunables=yes
ProtectKernelModules=yes
ProtectKernelLogs=yes
ProtectControlGroups=yes
ProtectProc=invisible
ProcSubset=pid
RestrictAddressFamilies=AF_UNIX AF_INET AF_INET6 AF_NETLINK
IPAddressDeny=any
IPAddressAllow=localhost
RestrictNamespaces=yes
RestrictRealtime=yes
RestrictSUIDSGID=yes
LockPersonality=yes
MemoryDenyWriteExecute=yes
RemoveIPC=yes
PrivateMounts=yes
KeyringMode=private
DevicePolicy=closed
SystemCallArchitectures=native
SystemCallFilter=@system-service
SystemCallFilter=~@privileged @resources
SystemCallErrorNumber=EPERM
UMask=0077
