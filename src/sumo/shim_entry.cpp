// sumo/shim_entry.cpp - the one exported symbol of libaev_sumo.so: the
// function table of the backend asked for.
#include "sumo/sumo_shim.h"

extern "C" const aev_sumo_api aev_sumo_api_libsumo;
extern "C" const aev_sumo_api aev_sumo_api_traci;

extern "C" __attribute__((visibility("default"))) const aev_sumo_api *
aev_sumo_shim_api(aev_sumo_backend backend) {
  switch (backend) {
  case AEV_SUMO_LIBSUMO:
    return &aev_sumo_api_libsumo;
  case AEV_SUMO_TRACI:
    return &aev_sumo_api_traci;
  }
  return nullptr;
}
