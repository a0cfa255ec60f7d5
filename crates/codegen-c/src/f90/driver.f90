! Driver: adaptive Dormand-Prince 5(4) integration, CSV output.
!
! Usage: ./model INPUT OUTPUT.csv, where INPUT holds, list-directed:
!   t0 tf rtol atol
!   ntimes
!   times(1:ntimes)            nondecreasing, not before t0
!   x0(1:nx)  p(1:np)  u(1:nu) (each list only when nonempty)
! Exit status: 0 success, 2 bad input, 3 integration failure.
program poincare_driver
  use, intrinsic :: iso_fortran_env, only: error_unit
  use, intrinsic :: ieee_arithmetic
  use poincare_model
  implicit none
  real(dp) :: t0, tf, rtol, atol, t, h
  real(dp), allocatable :: times(:)
  real(dp) :: x(max(nx, 1)), p(max(np, 1)), u(max(nu, 1)), k(max(nx, 1), 7)
  integer :: ntimes, j, ios, uin, uout, nsteps
  logical :: have_k1
  character(len=4096) :: inpath, outpath

  if (command_argument_count() /= 2) then
    write (error_unit, '(a)') 'error: usage: model INPUT OUTPUT.csv'
    stop 2
  end if
  call get_command_argument(1, inpath)
  call get_command_argument(2, outpath)
  open (newunit=uin, file=trim(inpath), status='old', action='read', iostat=ios)
  if (ios /= 0) call fail(2, 'cannot open the input file')
  read (uin, *, iostat=ios) t0, tf, rtol, atol
  if (ios /= 0) call fail(2, 'cannot read t0 tf rtol atol')
  read (uin, *, iostat=ios) ntimes
  if (ios /= 0 .or. ntimes < 1) call fail(2, 'cannot read the number of output times')
  allocate (times(ntimes))
  read (uin, *, iostat=ios) times
  if (ios /= 0) call fail(2, 'cannot read the output times')
  x = 0.0_dp
  p = 0.0_dp
  u = 0.0_dp
  if (nx > 0) read (uin, *, iostat=ios) x(1:nx)
  if (ios /= 0) call fail(2, 'cannot read the initial state')
  if (np > 0) read (uin, *, iostat=ios) p(1:np)
  if (ios /= 0) call fail(2, 'cannot read the parameters')
  if (nu > 0) read (uin, *, iostat=ios) u(1:nu)
  if (ios /= 0) call fail(2, 'cannot read the inputs')
  close (uin)
  if (.not. (rtol >= 0.0_dp .and. atol >= 0.0_dp .and. rtol + atol > 0.0_dp)) &
    call fail(2, 'tolerances must be nonnegative, not both zero')
  if (.not. (tf >= t0)) call fail(2, 'tf must not be before t0')
  do j = 1, ntimes
    if (.not. (times(j) >= merge(t0, times(max(j - 1, 1)), j == 1))) &
      call fail(2, 'output times must be nondecreasing and not before t0')
  end do

  open (newunit=uout, file=trim(outpath), status='replace', action='write', iostat=ios)
  if (ios /= 0) call fail(2, 'cannot open the output file')
  call write_header(uout)
  t = t0
  h = 0.0_dp
  nsteps = 0
  have_k1 = .false.
  do j = 1, ntimes
    call advance(times(j))
    call write_row(uout, t, x)
  end do
  close (uout)

contains

  subroutine fail(code, msg)
    integer, intent(in) :: code
    character(len=*), intent(in) :: msg
    write (error_unit, '(a)') 'error: '//msg
    if (code == 2) stop 2
    stop 3
  end subroutine fail

  ! Weighted RMS norm with scale atol + rtol*max(|a_i|, |b_i|).
  function wnorm(v, a, b) result(r)
    real(dp), intent(in) :: v(:), a(:), b(:)
    real(dp) :: r
    if (nx == 0) then
      r = 0.0_dp
    else
      r = sqrt(sum((v / (atol + rtol * max(abs(a), abs(b))))**2) / nx)
    end if
  end function wnorm

  ! Hairer's starting step.
  function initial_step(span) result(h1)
    real(dp), intent(in) :: span
    real(dp) :: h1, d0, d1, d2, h0, f1(max(nx, 1)), x1(max(nx, 1))
    d0 = wnorm(x(1:nx), x(1:nx), x(1:nx))
    d1 = wnorm(k(1:nx, 1), x(1:nx), x(1:nx))
    if (d0 < 1.0e-5_dp .or. d1 < 1.0e-5_dp) then
      h0 = 1.0e-6_dp
    else
      h0 = 0.01_dp * d0 / d1
    end if
    h0 = min(h0, span)
    x1 = x + h0 * k(:, 1)
    call rhs(t + h0, x1, u, p, f1)
    d2 = wnorm((f1(1:nx) - k(1:nx, 1)) / h0, x(1:nx), x(1:nx))
    if (max(d1, d2) <= 1.0e-15_dp) then
      h1 = max(1.0e-6_dp, h0 * 1.0e-3_dp)
    else
      h1 = (0.01_dp / max(d1, d2))**0.2_dp
    end if
    h1 = min(min(100.0_dp * h0, h1), span)
  end function initial_step

  ! Advances (t, x) to exactly t_end.
  subroutine advance(t_end)
    real(dp), intent(in) :: t_end
    real(dp), parameter :: c2 = 1.0_dp/5, c3 = 3.0_dp/10, c4 = 4.0_dp/5, c5 = 8.0_dp/9
    real(dp), parameter :: a21 = 1.0_dp/5, a31 = 3.0_dp/40, a32 = 9.0_dp/40
    real(dp), parameter :: a41 = 44.0_dp/45, a42 = -56.0_dp/15, a43 = 32.0_dp/9
    real(dp), parameter :: a51 = 19372.0_dp/6561, a52 = -25360.0_dp/2187, a53 = 64448.0_dp/6561, &
                           a54 = -212.0_dp/729
    real(dp), parameter :: a61 = 9017.0_dp/3168, a62 = -355.0_dp/33, a63 = 46732.0_dp/5247, &
                           a64 = 49.0_dp/176, a65 = -5103.0_dp/18656
    real(dp), parameter :: b1 = 35.0_dp/384, b3 = 500.0_dp/1113, b4 = 125.0_dp/192, &
                           b5 = -2187.0_dp/6784, b6 = 11.0_dp/84
    real(dp), parameter :: e1 = 71.0_dp/57600, e3 = -71.0_dp/16695, e4 = 71.0_dp/1920, &
                           e5 = -17253.0_dp/339200, e6 = 22.0_dp/525, e7 = -1.0_dp/40
    real(dp) :: y(max(nx, 1)), x1(max(nx, 1)), err(max(nx, 1)), hs, en, fac
    logical :: last
    if (.not. have_k1) then
      call rhs(t, x, u, p, k(:, 1))
      have_k1 = .true.
      if (nx > 0) then
        if (.not. all(ieee_is_finite(k(1:nx, 1)))) call fail(3, 'right-hand side not finite at the start')
      end if
    end if
    if (h <= 0.0_dp .and. t_end > t) h = initial_step(t_end - t)
    do while (t < t_end)
      hs = h
      last = .false.
      if (t + hs >= t_end) then
        hs = t_end - t
        last = .true.
      end if
      nsteps = nsteps + 1
      if (nsteps > 10000000) call fail(3, 'too many steps')
      y = x + hs * a21 * k(:, 1)
      call rhs(t + c2 * hs, y, u, p, k(:, 2))
      y = x + hs * (a31 * k(:, 1) + a32 * k(:, 2))
      call rhs(t + c3 * hs, y, u, p, k(:, 3))
      y = x + hs * (a41 * k(:, 1) + a42 * k(:, 2) + a43 * k(:, 3))
      call rhs(t + c4 * hs, y, u, p, k(:, 4))
      y = x + hs * (a51 * k(:, 1) + a52 * k(:, 2) + a53 * k(:, 3) + a54 * k(:, 4))
      call rhs(t + c5 * hs, y, u, p, k(:, 5))
      y = x + hs * (a61 * k(:, 1) + a62 * k(:, 2) + a63 * k(:, 3) + a64 * k(:, 4) + a65 * k(:, 5))
      call rhs(t + hs, y, u, p, k(:, 6))
      x1 = x + hs * (b1 * k(:, 1) + b3 * k(:, 3) + b4 * k(:, 4) + b5 * k(:, 5) + b6 * k(:, 6))
      call rhs(t + hs, x1, u, p, k(:, 7))
      err = hs * (e1 * k(:, 1) + e3 * k(:, 3) + e4 * k(:, 4) + e5 * k(:, 5) + e6 * k(:, 6) + e7 * k(:, 7))
      en = wnorm(err(1:nx), x(1:nx), x1(1:nx))
      if (.not. ieee_is_finite(en)) en = 1.0e10_dp
      if (en <= 1.0_dp) then
        if (en > 0.0_dp) then
          fac = 0.9_dp * en**(-0.2_dp)
        else
          fac = 5.0_dp
        end if
        if (last) then
          t = t_end
        else
          t = t + hs
        end if
        x = x1
        k(:, 1) = k(:, 7)
        ! A step shortened to land on an output time does not shrink the next one.
        if (.not. last .or. hs >= h) h = hs * min(5.0_dp, max(0.2_dp, fac))
      else
        h = hs * max(0.2_dp, 0.9_dp * en**(-0.2_dp))
      end if
      if (h < 16.0_dp * epsilon(1.0_dp) * max(abs(t), 1.0_dp)) call fail(3, 'step size too small')
    end do
  end subroutine advance

  subroutine write_row(unit, tt, xx)
    integer, intent(in) :: unit
    real(dp), intent(in) :: tt, xx(:)
    character(len=32) :: buf
    integer :: i
    write (buf, '(es25.17e3)') tt
    write (unit, '(a)', advance='no') trim(adjustl(buf))
    do i = 1, nx
      write (buf, '(es25.17e3)') xx(i)
      write (unit, '(a)', advance='no') ','//trim(adjustl(buf))
    end do
    write (unit, '(a)') ''
  end subroutine write_row
