function D = dhosmc_design_homogeneous (n, rho)
  % D = dhosmc_design_homogeneous (n, rho): closed-form homogeneous design (HCS toolbox,
  % mu = -1) with dV/dt = -rho. D has fields kind, n, K (1-by-n), P, X, Y, rho.
  D = dhosmc_mex ('design_homogeneous', n, rho);
end
