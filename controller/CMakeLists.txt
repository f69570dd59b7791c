# Eigen is public through fasp_gp (gp/friction_field.h includes it); controller's own headers
# do not include Eigen or Ipopt, so both are private here.
fasp_module(controller DEPS fasp_gp PRIVATE_DEPS Eigen3::Eigen PkgConfig::IPOPT)
