# Installation of units, configs and Cyclone configs (issue 8).
