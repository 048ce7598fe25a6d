#!/usr/bin/python3
"""Independent reference for issue 22 (analytic segments): seed 000 link 3, the robot held (strategy
rigid): a 50 kg person on a Kelvin-Voigt cover k = 800 N/m, c = 100 N s/m, bottoming at 0.06 m onto
k_b = 150000 N/m (the default hard core). SciPy solve_ivp DOP853 at rtol 1e-13, the kink and the end
of contact (F = 0 falling) as terminal events, one solve per side of the kink; the peak force from the
dense output on a 200001-point grid per segment (time of peak to ~3e-6 s only), the impulse as
m (v0 - v_end). Usage: /usr/bin/python3 scipy_seed000_rigid_events.py 0.5 0.2 ...
Cited by tests/unit/test_linear_segment.cpp and docs/validation.md ("Issue 22: analytic segments")."""
import sys, numpy as np
from scipy.integrate import solve_ivp
m,k,c,kb,db=50.,800.,100.,150000.,0.06
def run(v):
    t0=0.; y=[0.,v]; hard=False; ts=[];Fs=[]
    while True:
        kk=k+(kb if hard else 0.); f=kb*db if hard else 0.
        rhs=lambda t,y:[y[1],-(kk*y[0]+c*y[1]-f)/m]
        end=lambda t,y:kk*y[0]+c*y[1]-f; end.terminal=True; end.direction=-1
        kin=lambda t,y:(y[0]-db) if hard else (db-y[0]); kin.terminal=True; kin.direction=-1
        s=solve_ivp(rhs,(t0,2.),y,method='DOP853',rtol=1e-13,atol=1e-16,events=[end,kin],dense_output=True)
        tt=np.linspace(t0,s.t[-1],200001); Y=s.sol(tt); F=kk*Y[0]+c*Y[1]-f
        ts.append(tt);Fs.append(F)
        t0=s.t[-1]; y=s.y[:,-1].copy()
        if len(s.t_events[1]) and s.t_events[1][0]==t0: hard=not hard; y[0]=db; continue
        return t0, m*(v-y[1]), np.concatenate(ts), np.concatenate(Fs)
for v in map(float,sys.argv[1:]):
    d,J,T,F=run(v); i=np.argmax(F)
    print(v,'duration %.10g impulse %.10g peak %.10g at %.10g'%(d,J,F[i],T[i]), 'time above 50: %.6g'%((F>50).sum()*(T[1]-T[0]) if F.max()>50 else 0))
