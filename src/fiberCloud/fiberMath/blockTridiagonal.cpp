/*---------------------------------------------------------------------------*\
  foamfiber: flexible fibres in OpenFOAM flows
-------------------------------------------------------------------------------
License
    GPL-3.0-or-later, as OpenFOAM.

Description
    Block Thomas elimination and the dense Tikhonov alternative for the
    joint-force system (thesis 2.27 and appendix C; docs/model.md section 6).

SourceFiles
    blockTridiagonal.cpp

\*---------------------------------------------------------------------------*/

#include "blockTridiagonal.hpp"

namespace foamfiber
{

void solveBlockTridiagonal
(
    const int n,
    const Mat3* Q,
    const Mat3* S,
    const Mat3* T,
    const Vec3* V,
    Vec3* X,
    Mat3* SinvWork,
    Vec3* VWork
)
{
    if (n <= 0)
    {
        return;
    }

    // Forward elimination
    SinvWork[0] = S[0].inverse();
    VWork[0] = V[0];
    for (int k = 1; k < n; ++k)
    {
        const Mat3 L = Q[k]*SinvWork[k-1];
        const Mat3 Sp = S[k] - L*T[k-1];
        SinvWork[k] = Sp.inverse();
        VWork[k] = V[k] - L*VWork[k-1];
    }

    // Back substitution
    X[n-1] = SinvWork[n-1]*VWork[n-1];
    for (int k = n-2; k >= 0; --k)
    {
        const Vec3 rhs = VWork[k] - T[k]*X[k+1];
        X[k] = SinvWork[k]*rhs;
    }
}


void solveSymmetricBlockTridiagonal
(
    const int n,
    const small::Sym3* D,
    const small::Sym3* O,
    const small::V3* V,
    small::V3* X,
    small::Sym3* DinvWork,
    small::V3* VWork
)
{
    using namespace small;

    if (n <= 0)
    {
        return;
    }

    // Forward elimination: L = Q_k S'_{k-1}^{-1}, S'_k = S_k - L T_{k-1},
    // V'_k = V_k - L V'_{k-1}, with Q_k = T_{k-1} = O_{k-1}
    DinvWork[0] = inverse(D[0]);
    VWork[0] = V[0];
    for (int k = 1; k < n; ++k)
    {
        const M3 L = mul(O[k-1], DinvWork[k-1]);
        DinvWork[k] = inverse(D[k] - mulSym(L, O[k-1]));
        VWork[k] = V[k] - mul(L, VWork[k-1]);
    }

    // Back substitution: X_k = S'_k^{-1} (V'_k - T_k X_{k+1})
    X[n-1] = mul(DinvWork[n-1], VWork[n-1]);
    for (int k = n-2; k >= 0; --k)
    {
        X[k] = mul(DinvWork[k], VWork[k] - mul(O[k], X[k+1]));
    }
}


void assembleBlockTridiagonal
(
    const int n,
    const Mat3* Q,
    const Mat3* S,
    const Mat3* T,
    Eigen::MatrixXd& A
)
{
    const Eigen::Index m = 3*n;
    if (A.rows() != m || A.cols() != m)
    {
        A.resize(m, m);
    }
    A.setZero();
    for (int k = 0; k < n; ++k)
    {
        const Eigen::Index r = 3*k;
        if (k > 0)
        {
            A.block<3, 3>(r, r - 3) = Q[k];
        }
        A.block<3, 3>(r, r) = S[k];
        if (k < n-1)
        {
            A.block<3, 3>(r, r + 3) = T[k];
        }
    }
}


TikhonovSolver::TikhonovSolver()
:
    n_(-1)
{}


void TikhonovSolver::reserve(const int n)
{
    if (n == n_)
    {
        return;
    }
    n_ = n;
    const Eigen::Index m = 3*n;
    A_.resize(m, m);
    normal_.resize(m, m);
    b_.resize(m);
    rhs_.resize(m);
    x_.resize(m);
    lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(m);
}


double TikhonovSolver::solve
(
    const int n,
    const Mat3* Q,
    const Mat3* S,
    const Mat3* T,
    const Vec3* V,
    const double relativeAlpha,
    Vec3* X
)
{
    if (n <= 0)
    {
        return 0;
    }
    reserve(n);

    assembleBlockTridiagonal(n, Q, S, T, A_);
    for (int k = 0; k < n; ++k)
    {
        b_.segment<3>(3*k) = V[k];
    }

    const double alpha = relativeAlpha*A_.cwiseAbs().maxCoeff();

    // (A^T A + alpha^2 I) x = A^T b
    normal_.noalias() = A_.transpose()*A_;
    normal_.diagonal().array() += alpha*alpha;
    rhs_.noalias() = A_.transpose()*b_;

    lu_.compute(normal_);
    x_ = lu_.solve(rhs_);

    for (int k = 0; k < n; ++k)
    {
        X[k] = x_.segment<3>(3*k);
    }
    return alpha;
}

} // End namespace foamfiber

// ************************************************************************* //
