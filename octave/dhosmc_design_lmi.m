function D = dhosmc_design_lmi (n, rho1, rho2, Delta, objective)
  % D = dhosmc_design_lmi (n, rho1, rho2, Delta [, objective]): the LMI design of Theorem 1,
  % (LMI_imp_Rn), solved with CSDP and verified. objective: 'balanced' (default), 'trace',
  % 'gain' or 'feasibility'. D has fields kind, n, K, P, X, Y, rho1, rho2, Delta, objective,
  % margins.
  if nargin < 5
    D = dhosmc_mex ('design_lmi', n, rho1, rho2, Delta);
  else
    D = dhosmc_mex ('design_lmi', n, rho1, rho2, Delta, objective);
  end
end
