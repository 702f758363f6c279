# sscm_linear.fmu: the linear compaction-coefficient law behind the common FMU interface.
sscm_add_fmu(NAME sscm_linear SOURCES linear_model.cpp)
