this is not a SUMO network
